"""Insert plug: push the held plug into its socket until it seats (about 40 N)."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.robot.geoms import RobotGeoms, touching
from teleop.robot.panda_model import HAND_TO_FINGERTIP, ToolSpec
from teleop.tasks.base import Task, TaskMonitor, TaskProgress, TaskVariation
from teleop.tasks.spring_slide import SlideClick, SpringSlide

PLUG_HALF = (0.011, 0.011, 0.035)
"""m, half extents of the plug; its tip sticks 3 cm out below the finger pads."""
PLUG_TIP = HAND_TO_FINGERTIP + 0.04
HOLE_HALF = 0.019
"""m, half width of the socket opening (8 mm clearance each side: a guiding funnel)."""
SOCKET_TOP = 0.08
"""m, nominal height of the socket rim above the table."""
FREE_DEPTH = 0.008
"""m, the plug slides freely this far before it meets the spring contacts."""
STROKE = 0.012
"""m, travel of the spring contacts to the seat."""
FULL_DEPTH = FREE_DEPTH + STROKE
CLICK_TRAVEL = 0.004
"""m, the contacts' latch gives way (the plug clicks in) this far above the seat."""
LOOSE_FRACTION = 0.6
"""Partly inserted: past the free funnel and into the spring contacts, short of the click."""
STRICT_MARGIN = 0.0005
"""m, within this of the seat: the strict criterion (seated, on the stop)."""


def socket_slide(variation: TaskVariation) -> SpringSlide:
    h = variation.hidden
    return SpringSlide(STROKE, h["preload"], h["seat_force"], CLICK_TRAVEL)


class PlugMonitor(TaskMonitor):
    def __init__(self, model: mujoco.MjModel, slide: SpringSlide) -> None:
        self._click = SlideClick(model, "socket_contacts", slide)
        self._contacts = frozenset({model.geom("socket_contacts").id})
        self._socket = frozenset(
            model.geom(n).id
            for n in (
                "socket_wall_0",
                "socket_wall_1",
                "socket_wall_2",
                "socket_wall_3",
                "socket_contacts",
            )
        )
        self._robot = RobotGeoms.of(model)
        self._loose = self._strict = False

    def apply(self, data: mujoco.MjData) -> None:
        self._click.apply(data)

    def update(self, data: mujoco.MjData) -> TaskProgress:
        pressed = self._click.depth(data)
        touching_contacts = pressed > 1e-4 or touching(data, self._robot, self._contacts)
        depth = FREE_DEPTH + pressed if touching_contacts else 0.0
        self._loose |= depth > LOOSE_FRACTION * FULL_DEPTH
        self._strict |= depth >= FULL_DEPTH - STRICT_MARGIN
        return TaskProgress(
            phase_cue=min(max(depth / FULL_DEPTH, 0.0), 1.0),
            contact=touching(data, self._robot, self._socket),
            loose=self._loose,
            strict=self._strict,
        )


class InsertPlug(Task):
    name = "insert_plug"
    instruction = "insert the plug into the socket until it is fully seated"
    required_force = "seat_force"
    tool = ToolSpec(
        name="plug",
        length=PLUG_TIP,
        mass=0.08,
        half_size=PLUG_HALF,
        rgba=(0.95, 0.95, 0.9, 1.0),
        friction=0.15,
    )

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        seat = rng.uniform(30.0, 60.0)
        return TaskVariation(
            visible={"socket_x": rng.uniform(0.44, 0.54), "socket_y": rng.uniform(-0.08, 0.08)},
            hidden={
                "seat_force": seat,
                "preload": seat - rng.uniform(8.0, 14.0),
                "height_offset": rng.uniform(-0.002, 0.002),
            },
        )

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        v, h = variation.visible, variation.hidden
        top = SOCKET_TOP + h["height_offset"]
        socket = spec.worldbody.add_body(name="socket", pos=[v["socket_x"], v["socket_y"], 0.0])
        base_h = top - 0.035
        socket.add_geom(
            name="socket_base",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.05, 0.05, base_h / 2],
            pos=[0, 0, base_h / 2],
            rgba=[0.3, 0.3, 0.32, 1.0],
            contype=1,
            conaffinity=1,
        )
        wall_t, wall_h = 0.01, 0.035 / 2
        off = HOLE_HALF + wall_t
        walls = [
            ([off, 0], [wall_t, off + wall_t]),
            ([-off, 0], [wall_t, off + wall_t]),
            ([0, off], [HOLE_HALF, wall_t]),
            ([0, -off], [HOLE_HALF, wall_t]),
        ]
        for i, (xy, half) in enumerate(walls):
            socket.add_geom(
                name=f"socket_wall_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[half[0], half[1], wall_h],
                pos=[xy[0], xy[1], top - wall_h],
                rgba=[0.95, 0.95, 0.95, 1.0],
                contype=1,
                conaffinity=1,
                friction=[0.1, 0.005, 0.0001],
            )
        body = socket_slide(variation).add(
            socket, "socket_contacts", [0.0, 0.0, top - FREE_DEPTH - 0.003]
        )
        body.add_geom(
            name="socket_contacts",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[HOLE_HALF - 0.001, HOLE_HALF - 0.001, 0.003],
            rgba=[0.8, 0.6, 0.2, 1.0],
            contype=1,
            conaffinity=1,
        )

    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        return PlugMonitor(model, socket_slide(variation))

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        x, y = visible["socket_x"], visible["socket_y"]
        return OperatorPlan(
            above=(x, y, SOCKET_TOP + 0.05),
            contact_height=SOCKET_TOP - FREE_DEPTH,
            path=((x, y),),
            force_start=8.0,
            force_rate=10.0,
            force_max=70.0,
            done_cue=0.98,
            felt_done=True,
            hold=0.1,
            gripper=PLUG_HALF[0],
        )
