"""Tasks with planted faults for the conformance check and the task interface, named by
``tests.teleop.plugins.fakes:Class`` references. Each is the pump with one thing wrong."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.tasks.base import Task, TaskVariation
from teleop.tasks.pump_bottle import PumpBottle


class PeekingPlan(PumpBottle):
    """Its plan reads the hidden full force it kept from ``build``."""

    name = "peeking_plan"

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        self._seen = dict(variation.hidden)
        super().build(spec, variation)

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        return replace(super().plan(visible), force_max=self._seen["full_force"] + 15.0)


class WeakOperator(PumpBottle):
    """Its operator never dares push past 12 N: below every draw's preload."""

    name = "weak_operator"

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        return replace(super().plan(visible), force_max=12.0)


class ReplayBeaten(PumpBottle):
    """Its hidden values change nothing a press meets: a replay of one seed succeeds on all."""

    name = "replay_beaten"

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        drawn = super().sample(rng)
        return TaskVariation(
            drawn.visible,
            {"full_force": 36.0, "preload": 26.0, "height_offset": 0.0, "label": rng.uniform()},
        )


class NoPlan(Task):
    """Missing a method."""

    name = "no_plan"
    instruction = "do something"
    tool = PumpBottle.tool

    def sample(self, rng):
        raise NotImplementedError

    def build(self, spec, variation):
        raise NotImplementedError

    def monitor(self, model, variation):
        raise NotImplementedError


class NoTool(PumpBottle):
    """Missing a class attribute (``tool`` set to something that is not a ToolSpec)."""

    name = "no_tool"
    tool = "fingertips"  # type: ignore[assignment]


class TakenName(PumpBottle):
    """A different class under a built-in's name."""

    name = "pump_bottle"


def not_a_task() -> None:
    """A function, not a Task class."""


class NoInstruction(Task):
    """The four methods (the pump's), no ``instruction``."""

    name = "no_instruction"
    tool = PumpBottle.tool
    sample, build, monitor, plan = (
        PumpBottle.sample,
        PumpBottle.build,
        PumpBottle.monitor,
        PumpBottle.plan,
    )
