"""Flip rocker switch: press the raised side of a bistable rocker past its detent (about 7 N)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.robot.geoms import RobotGeoms, touching
from teleop.robot.panda_model import ToolSpec
from teleop.tasks.base import Task, TaskMonitor, TaskProgress, TaskVariation

THROW = 0.2
"""rad, the rocker rests tilted by -THROW (off) or +THROW (on); the joint angle is 0 when off
and 2 THROW when on, so the model's default state is "off"."""
ARM = 0.022
"""m, from the hinge to where the operator presses."""
HOUSING_TOP = 0.06
"""m, nominal height of the hinge above the table."""
ROCKER_HALF = (0.032, 0.016, 0.005)
FLIPPED = 0.1
"""rad past the centre: flipped for good."""


class RockerMonitor(TaskMonitor):
    def __init__(self, model: mujoco.MjModel, detent_torque: float) -> None:
        joint = model.joint("rocker")
        self._qadr, self._vadr = model.jnt_qposadr[joint.id], model.jnt_dofadr[joint.id]
        self._torque = detent_torque
        self._rocker = frozenset({model.geom("rocker").id})
        self._robot = RobotGeoms.of(model)
        self._contacted = False

    def apply(self, data: mujoco.MjData) -> None:
        # The detent pushes the rocker to whichever end is nearer: two stable states. Plain
        # floats: NumPy's scalar path costs microseconds a call, and this runs at 1 kHz.
        tilt = float(data.qpos[self._qadr]) - THROW
        data.qfrc_applied[self._vadr] = self._torque * math.tanh(tilt / 0.02)

    def update(self, data: mujoco.MjData) -> TaskProgress:
        angle = float(data.qpos[self._qadr]) - THROW  # tilt from the centre
        contact = touching(data, self._robot, self._rocker)
        self._contacted |= contact
        return TaskProgress(
            phase_cue=min(max((angle + THROW) / (THROW + FLIPPED), 0.0), 1.0),
            contact=contact,
            loose=self._contacted,
            strict=angle > FLIPPED and not contact,
        )


class FlipRockerSwitch(Task):
    name = "flip_rocker_switch"
    instruction = "flip the rocker switch on"
    tool = ToolSpec()
    required_force = "trigger_force"
    hidden_defeats_replay = False  # a replay flips it 10/10 (docs/teleoperation.md)

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        return TaskVariation(
            visible={"switch_x": rng.uniform(0.44, 0.54), "switch_y": rng.uniform(-0.08, 0.08)},
            hidden={
                "trigger_force": rng.uniform(5.0, 9.0),
                "height_offset": rng.uniform(-0.004, 0.004),
            },
        )

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        v, h = variation.visible, variation.hidden
        top = HOUSING_TOP + h["height_offset"]
        housing = spec.worldbody.add_body(name="switch", pos=[v["switch_x"], v["switch_y"], 0.0])
        housing.add_geom(
            name="switch_housing",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.045, 0.03, (top - 0.008) / 2],
            pos=[0, 0, (top - 0.008) / 2],
            rgba=[0.2, 0.2, 0.22, 1.0],
            contype=1,
            conaffinity=1,
        )
        off = [np.cos(-THROW / 2), 0.0, np.sin(-THROW / 2), 0.0]  # tilted -THROW about y
        rocker = housing.add_body(name="rocker", pos=[0.0, 0.0, top], quat=off)
        rocker.mass = 0.01
        rocker.inertia = [2e-6, 4e-6, 4e-6]
        rocker.explicitinertial = True
        joint = rocker.add_joint(
            name="rocker",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 1.0, 0.0],
            range=[0.0, 2 * THROW],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        joint.damping = [0.002, 0.0, 0.0]
        joint.armature = 1e-4
        rocker.add_geom(
            name="rocker",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(ROCKER_HALF),
            rgba=[0.85, 0.15, 0.1, 1.0],
            contype=1,
            conaffinity=1,
        )
        spec.add_exclude(bodyname1="switch", bodyname2="rocker")

    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        torque = variation.hidden["trigger_force"] * ARM * np.cos(THROW)
        return RockerMonitor(model, torque)

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        x, y = visible["switch_x"] + ARM * np.cos(THROW), visible["switch_y"]
        z = HOUSING_TOP + ARM * np.sin(THROW) + ROCKER_HALF[2]
        return OperatorPlan(
            above=(x, y, z + 0.05),
            contact_height=z,
            path=((x, y),),
            force_start=3.0,
            force_rate=5.0,
            force_max=18.0,
            done_cue=1.0,
            felt_done=True,
            click_drop=1.5,
            hold=0.2,
        )
