"""What a task is: a seeded variation, a scene builder, a progress monitor and an operator plan."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.robot.panda_model import ToolSpec


@dataclass(frozen=True)
class TaskVariation:
    """One episode's draw. ``visible`` is what cameras and a perception system can see;
    ``hidden`` are contact parameters that neither cameras nor the robot state reveal."""

    visible: dict[str, float]
    hidden: dict[str, float]


@dataclass(frozen=True)
class TaskProgress:
    """Task state as the detectors see it (they may read the simulator: they are the judge)."""

    phase_cue: float = 0.0
    """0..1, the visible completion (pump stroke, insertion depth, cleaned area, flip angle)."""
    contact: bool = False
    """The robot touches the task object now."""
    loose: bool = False
    """The loose criterion has been met at some time."""
    strict: bool = False
    """The strict criterion holds (pump, plug: was met; switch: flipped and staying)."""


class TaskMonitor(ABC):
    """Per-episode detector; ``update`` runs at 100 Hz, ``apply`` before every physics step."""

    def apply(self, data: mujoco.MjData) -> None:  # noqa: B027 - optional hook
        """Add task forces (a detent, say) to ``data.qfrc_applied``."""

    @abstractmethod
    def update(self, data: mujoco.MjData) -> TaskProgress:
        """Advance the detectors and return the progress so far."""

    def finish(self, data: mujoco.MjData) -> TaskProgress:
        """Final verdict at the end of the episode; defaults to the last update."""
        return self.update(data)


class Task(ABC):
    """A registered task. Subclasses set the class attributes and implement four methods.

    ``vtb tasks check`` (:mod:`teleop.taskdev.conformance`) tests a task against this contract; the
    guide is ``docs/your-own-task.md``."""

    name: ClassVar[str]
    """The registered name: letters, digits and ``_ . + -``; it goes into file names."""
    instruction: ClassVar[str]
    """The language instruction a policy is given."""
    tool: ClassVar[ToolSpec]
    """The tool held in the closed hand; its tip is the tool point, the frame of every pose."""
    required_force: ClassVar[str | None] = None
    """Name of the hidden parameter that is the force the task needs (N), for analysis
    only; None when the task names none."""
    cue_monotone: ClassVar[bool] = False
    """The monitor's ``phase_cue`` never falls within an episode (a cleaned area); the check
    holds the task to it when True."""
    hidden_defeats_replay: ClassVar[bool] = True
    """The hidden variation makes an open-loop replay of one seed's leader trajectory succeed
    clearly less often on other seeds than the operator. A task that tests regulation and
    positioning rather than hidden force sets False, and the check reports that property as
    not claimed instead of failing it."""

    @abstractmethod
    def sample(self, rng: np.random.Generator) -> TaskVariation:
        """Draw the visible placement and the hidden contact parameters."""

    @abstractmethod
    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        """Add the task's objects to a scene spec."""

    @abstractmethod
    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        """A fresh detector for one episode on the compiled scene."""

    @abstractmethod
    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        """The operator's plan, from what it can see only (never the hidden parameters)."""
