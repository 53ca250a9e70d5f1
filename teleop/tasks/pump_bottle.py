"""Pump bottle: press the pump head down through its full stroke, past its click (28-50 N)."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.robot.geoms import RobotGeoms, touching
from teleop.robot.panda_model import ToolSpec
from teleop.tasks.base import Task, TaskMonitor, TaskProgress, TaskVariation
from teleop.tasks.spring_slide import SlideClick, SpringSlide

STROKE = 0.015
"""m, full stroke of the pump head."""
BOTTLE_HEIGHT = 0.16
"""m, nominal height of the pump head's top above the table."""
HEAD_HALF = 0.008
LOOSE_DEPTH = 0.003
"""m, pressed at least this far: the loose criterion."""
CLICK_TRAVEL = 0.004
"""m, the head clicks (the valve snaps open) this far above its bottom stop."""
STRICT_MARGIN = 0.0005
"""m, within this of the bottom stop: the strict criterion (full press, on the stop)."""


def pump_slide(variation: TaskVariation) -> SpringSlide:
    h = variation.hidden
    return SpringSlide(STROKE, h["preload"], h["full_force"], CLICK_TRAVEL)


class PumpMonitor(TaskMonitor):
    def __init__(self, model: mujoco.MjModel, slide: SpringSlide) -> None:
        self._click = SlideClick(model, "pump_head", slide)
        self._head = frozenset({model.geom("pump_head").id})
        self._robot = RobotGeoms.of(model)
        self._loose = self._strict = False

    def apply(self, data: mujoco.MjData) -> None:
        self._click.apply(data)

    def update(self, data: mujoco.MjData) -> TaskProgress:
        depth = self._click.depth(data)
        self._loose |= depth >= LOOSE_DEPTH
        self._strict |= depth >= STROKE - STRICT_MARGIN
        return TaskProgress(
            phase_cue=min(max(depth / STROKE, 0.0), 1.0),
            contact=touching(data, self._robot, self._head),
            loose=self._loose,
            strict=self._strict,
        )


class PumpBottle(Task):
    name = "pump_bottle"
    instruction = "press the pump head of the bottle all the way down"
    tool = ToolSpec()
    required_force = "full_force"

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        full = rng.uniform(28.0, 50.0)
        return TaskVariation(
            visible={"bottle_x": rng.uniform(0.44, 0.54), "bottle_y": rng.uniform(-0.08, 0.08)},
            hidden={
                "full_force": full,
                "preload": full - rng.uniform(8.0, 14.0),
                "height_offset": rng.uniform(-0.006, 0.006),
            },
        )

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        v, h = variation.visible, variation.hidden
        top = BOTTLE_HEIGHT + h["height_offset"]
        body_h = top - 0.05
        bottle = spec.worldbody.add_body(name="bottle", pos=[v["bottle_x"], v["bottle_y"], 0.0])
        bottle.add_geom(
            name="bottle",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[0.045, body_h / 2, 0],
            pos=[0, 0, body_h / 2],
            rgba=[0.85, 0.9, 1.0, 1.0],
            contype=1,
            conaffinity=1,
        )
        bottle.add_geom(
            name="pump_neck",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[0.008, 0.02, 0],
            pos=[0, 0, body_h + 0.02],
            rgba=[0.95, 0.95, 0.95, 1.0],
            contype=0,
            conaffinity=0,
        )
        head = pump_slide(variation).add(bottle, "pump_head", [0.0, 0.0, top - HEAD_HALF])
        head.add_geom(
            name="pump_head",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.028, 0.028, HEAD_HALF],
            rgba=[0.2, 0.6, 0.9, 1.0],
            contype=1,
            conaffinity=1,
            friction=[0.8, 0.005, 0.0001],
        )

    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        return PumpMonitor(model, pump_slide(variation))

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        x, y = visible["bottle_x"], visible["bottle_y"]
        return OperatorPlan(
            above=(x, y, BOTTLE_HEIGHT + 0.06),
            contact_height=BOTTLE_HEIGHT,
            path=((x, y),),
            force_start=8.0,
            force_rate=10.0,
            force_max=60.0,
            done_cue=0.97,
            felt_done=True,
            hold=0.1,
        )
