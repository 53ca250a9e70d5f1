"""The study's settings (``vtb benchmark``): its methods, seeds and scale, apart from the
study's stages so that the command line reads them without loading torch."""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import ConfigError, require_positive
from study.corrections.dagger_config import DaggerConfig

TRIAL_LIMIT = 90.0
"""s, the paper's time limit per trial."""
DEMO_SEED = 1000
EVAL_SEED = 100000
"""Evaluation seeds start far from the demonstration seeds: unseen variations."""
METHODS = (
    "backbone",
    "vt-bridge",
    "vt-bridge-executed",
    "vla-touch-refiner",
    "privileged-residual",
    "expert-at-contact",
    "force-backbone",
    "vt-bridge+corrections",
)
"""Evaluated per task in this order; privileged-residual, expert-at-contact and force-backbone
are the bounds and the tactile baseline. ``vt-bridge+corrections`` (the correction loop,
``study.corrections.dagger``, from the vt-bridge adapter) is optional: not run unless asked for."""
CORRECTIONS = "vt-bridge+corrections"
CHUNK_FORCE_METHOD = "vt-bridge-chunk-force"
"""The vt-bridge adapter with its force window held at each chunk's start (``vtb eval
--force-update chunk``): a diagnostic of the fast loop, run outside the benchmark."""
DEFAULT_METHODS = tuple(m for m in METHODS if m != CORRECTIONS)


def correction_method(round_: int) -> str:
    """The study's name for the adapter after ``round_`` rounds of corrections."""
    return f"{CORRECTIONS}-r{round_}"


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
    trial_limit: float = 90.0
    methods: tuple[str, ...] = DEFAULT_METHODS
    """Which of ``METHODS`` to train and evaluate."""
    correction_rounds: int = 1
    """Rounds of the correction loop (``vt-bridge+corrections``)."""
    correction_episodes: int = 20
    """Corrected rollouts per round."""

    def __post_init__(self) -> None:
        unknown = [m for m in self.methods if m not in METHODS]
        if unknown or not self.methods:
            raise ConfigError(f"unknown methods {unknown}; known: {', '.join(METHODS)}")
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
        last = DaggerConfig.seed + self.correction_rounds * self.correction_episodes
        if CORRECTIONS in self.methods and last > EVAL_SEED:
            raise ConfigError(
                f"--correction-rounds {self.correction_rounds} x --correction-episodes "
                f"{self.correction_episodes}: rollout seeds would reach the evaluation seeds "
                f"({EVAL_SEED} on)"
            )
