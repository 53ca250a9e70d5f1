"""What the registry knows of a method: the run it needs, its backbone, how it is trained in the
study and how its policy is built for a trial. Light: the builders import what they need."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dataset.residuals.choices import Space, Target
from study.methods.names import MethodName

if TYPE_CHECKING:
    from core.executors.base import Executor
    from dataset.backbone import Backbone
    from teleop.command_source import CommandSource
    from teleop.config import TeleopConfig
    from teleop.tasks.base import Task

BACKBONE_FOLDER = "backbone"
"""A task's study folder holds the embedded backbone here."""


@dataclass(frozen=True)
class TrainJob:
    """One task's training of a study run: where its inputs are and how long to train."""

    task: str
    lerobot: Path
    """The task's LeRobot export (``local/TASK``)."""
    run: Path
    residuals: Path | None
    """The residual set of the run's target, if it trains on one."""
    target: Target | None
    backbone_steps: int
    adapter_steps: int
    refiner_steps: int
    executor: Executor | None
    log: Callable[[str], None]
    policy: str = "act"
    """The backbone's lerobot policy type."""
    init: str | None = None
    """The pretrained checkpoint the backbone starts from (``vtb train-backbone --init``)."""
    peft: bool = False
    """Fine-tuned through LoRA (``--peft``)."""


@dataclass(frozen=True)
class StudyRun:
    """A run a method needs in each task's study folder, and how ``vtb benchmark`` trains it
    (``train`` skips a run already trained as far as asked, and resumes an unfinished one)."""

    folder: str
    train: Callable[[TrainJob], None]
    residuals: Target | None = None
    """The residual set it trains on (None: the LeRobot export)."""


@dataclass(frozen=True)
class TrialContext:
    """What a method's policy is built from, once per trial."""

    backbone: Backbone
    model: Any
    """What the method's ``load`` gave for its run (None when it needs no run)."""
    task: Task
    visible: dict[str, float]
    seed: int
    space: Space
    latency_ticks: int
    """Backbone latency in 30 Hz ticks."""
    name: str
    """The name in the tables, and the recording's source."""
    config: TeleopConfig
    prefetch_ticks: int = 0
    """Ticks before a chunk's end at which the next is asked for (``adapter.policy``)."""

    def policy_kwargs(self) -> dict[str, Any]:
        """The keyword arguments every slow-fast policy takes."""
        return dict(
            tool=self.task.tool,
            visible=self.visible,
            instruction=self.task.instruction,
            seed=self.seed,
            space=self.space,
            latency_ticks=self.latency_ticks,
            prefetch_ticks=self.prefetch_ticks,
            name=self.name,
        )


@dataclass(frozen=True)
class Method:
    """One study method: the entry of the registry."""

    name: MethodName
    build: Callable[[TrialContext], CommandSource]
    """The trial's policy."""
    run_flag: str | None = None
    """The ``vtb eval`` flag that gives its run; None: it needs no run."""
    load: Callable[[str], Any] | None = None
    """Loads its run (a folder) into ``TrialContext.model``; refuses a wrong one."""
    space_from_run: bool = False
    """Its run's residual manifest says the policy's space (else joint)."""
    study_run: StudyRun | None = None
    """What ``vtb benchmark`` trains for it (None: nothing)."""
    backbone: str = BACKBONE_FOLDER
    """The study folder of the backbone it runs on."""
    reads_hidden: bool = False
    """The policy is given the trial's hidden parameters (a PRIVILEGED bound)."""
    in_study: bool = True
    """One of ``vtb benchmark``'s methods."""
    by_default: bool = True
    """Run by ``vtb benchmark`` unless other methods are named."""

    @property
    def needs_run(self) -> bool:
        return self.load is not None
