"""The study's settings (``vtb benchmark``): its methods, seeds and scale, apart from the
study's stages so that the command line reads them without loading torch."""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import ConfigError, require_positive
from study.corrections.dagger_config import DaggerConfig
from study.evaluation.settings import TRIAL_LIMIT
from study.methods.names import MethodName
from study.methods.registry import DEFAULT_METHODS, STUDY_METHODS
from study.seeds import DEMO_SEED, require_clear_of_evaluation
from study.training.backbones.registry import BACKBONE_POLICIES, DEFAULT_POLICY


@dataclass(frozen=True)
class StudyConfig:
    tasks: tuple[str, ...] = (
        "pump_bottle",
        "clean_whiteboard",
        "insert_plug",
        "flip_rocker_switch",
    )
    demos: int = 50
    trials: int = 20
    backbone_steps: int = 6000
    adapter_steps: int = 10000
    refiner_steps: int = 3000
    workers: int = 2
    trial_limit: float = TRIAL_LIMIT
    """s per trial."""
    methods: tuple[str, ...] = DEFAULT_METHODS
    """Which of ``STUDY_METHODS`` to train and evaluate."""
    correction_rounds: int = 1
    """Rounds of the correction loop (``vt-bridge+corrections``)."""
    correction_episodes: int = 20
    """Corrected rollouts per round."""
    policy: str = DEFAULT_POLICY
    """The backbone's lerobot policy type (``vtb train-backbone --policy``)."""
    demo_seed: int = DEMO_SEED
    """The first demonstration's seed: another pool of demonstrations starts elsewhere."""
    init: str | None = None
    """A pretrained checkpoint the backbone starts from (``vtb train-backbone --init``)."""
    peft: bool = False
    """The backbone fine-tunes ``init`` through LoRA (``vtb train-backbone --peft``)."""

    @property
    def backbone_label(self) -> str:
        """The backbone in folder and file names: its policy type, and how it was started
        (``-init``: all of a pretrained checkpoint fine-tuned; ``-lora``: its LoRA adapters)."""
        how = "" if self.init is None else ("-lora" if self.peft else "-init")
        return f"{self.policy}{how}"

    def __post_init__(self) -> None:
        unknown = [m for m in self.methods if m not in STUDY_METHODS]
        if unknown or not self.methods:
            raise ConfigError(f"unknown methods {unknown}; known: {', '.join(STUDY_METHODS)}")
        if not self.tasks:
            raise ConfigError("--tasks: give at least one task")
        for flag, value in (
            ("--demos", self.demos),
            ("--trials", self.trials),
            ("--backbone-steps", self.backbone_steps),
            ("--adapter-steps", self.adapter_steps),
            ("--refiner-steps", self.refiner_steps),
            ("--workers", self.workers),
            ("--trial-limit", self.trial_limit),
            ("--correction-rounds", self.correction_rounds),
            ("--correction-episodes", self.correction_episodes),
        ):
            require_positive(flag, value)
        BACKBONE_POLICIES.require(self.policy)
        if self.peft and self.init is None:
            raise ConfigError(
                "--peft fine-tunes a pretrained checkpoint: give --init PRETRAINED_DIR"
            )
        if self.demo_seed < 0:
            raise ConfigError(f"--demo-seed must be non-negative, got {self.demo_seed}")
        require_clear_of_evaluation(
            f"--demo-seed {self.demo_seed} with --demos {self.demos}",
            self.demo_seed,
            self.demos,
            kind="demonstration",
        )
        if MethodName.CORRECTIONS in self.methods:
            require_clear_of_evaluation(
                f"--correction-rounds {self.correction_rounds} x --correction-episodes "
                f"{self.correction_episodes}",
                DaggerConfig.seed,
                self.correction_rounds * self.correction_episodes,
            )
