"""Touch-latch box: press the lid until its latch lets go, then let go so it pops open.

Built only through :mod:`teleop.tasks.api`. Unlike pressing a pump, the press alone does not
finish it: the lid opens only when the hand eases off after the catch has let go, so a policy
that stops short of the catch, or never lets go, fails. The catch's force and the lid's height
error are hidden; the box's place on the table is visible. Units: m, N, s; base frame.
"""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.tasks.api import (
    OperatorPlan,
    RobotGeoms,
    Task,
    TaskMonitor,
    TaskProgress,
    TaskVariation,
    ToolSpec,
    touching,
)
from vtb_touch_latch.latch import LatchState, TouchLatch

LID_TOP = 0.14
"""m, nominal height of the closed lid's top above the table."""
LID_HALF = (0.045, 0.045, 0.005)
"""m, half extents of the lid."""
STROKE = 0.012
"""m, press travel from closed to the bottom stop."""
CATCH_TRAVEL = 0.004
"""m above the bottom stop where the catch lets go."""
POP = 0.02
"""m the lid rises when it opens."""
LOOSE_DEPTH = 0.003
"""m, pressed at least this far: the loose criterion."""
OPEN_FRACTION = 0.8
"""Released and risen to this fraction of ``POP``: the strict criterion (the lid is open)."""


def latch_of(variation: TaskVariation) -> TouchLatch:
    h = variation.hidden
    return TouchLatch(STROKE, POP, CATCH_TRAVEL, h["preload"], h["latch_force"], h["pop_force"])


class TouchLatchMonitor(TaskMonitor):
    """The judge: reads the lid's joint and the latch state (the simulator), not the operator."""

    def __init__(self, model: mujoco.MjModel, latch: TouchLatch) -> None:
        self._latch = LatchState(model, "lid", latch)
        self._lid = frozenset({model.geom("lid").id})
        self._robot = RobotGeoms.of(model)
        self._loose = self._strict = False

    def apply(self, data: mujoco.MjData) -> None:
        self._latch.apply(data)

    def update(self, data: mujoco.MjData) -> TaskProgress:
        q = self._latch.q(data)
        self._loose |= -q >= LOOSE_DEPTH
        self._strict |= self._latch.released and q >= OPEN_FRACTION * POP
        # What a camera sees: how far the lid is pressed, and the lid standing open.
        cue = 1.0 if self._strict else min(max(-q / STROKE, 0.0), 1.0)
        return TaskProgress(
            phase_cue=cue,
            contact=touching(data, self._robot, self._lid),
            loose=self._loose,
            strict=self._strict,
        )


class TouchLatchBox(Task):
    name = "touch_latch"
    instruction = "press the lid of the box until it clicks, then let go so it pops open"
    tool = ToolSpec()

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        """Visible: the box's place, m. Hidden: the catch's force and the press's preload, N,
        the pop spring, N, and the lid's height error, m."""
        latch = rng.uniform(25.0, 45.0)
        return TaskVariation(
            visible={"box_x": rng.uniform(0.44, 0.54), "box_y": rng.uniform(-0.08, 0.08)},
            hidden={
                "latch_force": latch,
                "preload": latch - rng.uniform(8.0, 14.0),
                "pop_force": rng.uniform(3.0, 6.0),
                "height_offset": rng.uniform(-0.005, 0.005),
            },
        )

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        """The box, its lid on the latch's slide, on the table."""
        v, h = variation.visible, variation.hidden
        top = LID_TOP + h["height_offset"]
        box_top = top - 2 * LID_HALF[2] - STROKE - 0.002  # the lid's stop is the joint's
        box = spec.worldbody.add_body(name="latch_box", pos=[v["box_x"], v["box_y"], 0.0])
        box.add_geom(
            name="latch_box",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.05, 0.05, box_top / 2],
            pos=[0, 0, box_top / 2],
            rgba=[0.35, 0.55, 0.35, 1.0],
        )
        lid = latch_of(variation).add(box, "lid", [0.0, 0.0, top - LID_HALF[2]])
        lid.add_geom(
            name="lid",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(LID_HALF),
            rgba=[0.9, 0.85, 0.6, 1.0],
            friction=[0.8, 0.005, 0.0001],
        )

    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        return TouchLatchMonitor(model, latch_of(variation))

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        """Above the lid's centre, down to its nominal top, press harder until the catch is
        felt to let go, hold briefly, let go (the operator's release lets it pop)."""
        x, y = visible["box_x"], visible["box_y"]
        return OperatorPlan(
            above=(x, y, LID_TOP + 0.06),
            contact_height=LID_TOP,
            path=((x, y),),
            force_start=8.0,
            force_rate=10.0,
            force_max=60.0,
            done_cue=0.97,
            felt_done=True,
            hold=0.1,
        )
