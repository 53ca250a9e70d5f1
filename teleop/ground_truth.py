"""The simulator's true contact wrench on the robot: for validation only, never for control."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.tasks.base import RobotGeoms


def contact_wrench(
    model: mujoco.MjModel, data: mujoco.MjData, robot: RobotGeoms, point: np.ndarray
) -> np.ndarray:
    """Franka-sign wrench (6,) at ``point`` (3,), base frame: what the robot exerts on the scene.

    Sums ``mj_contactForce`` over every contact between a robot geom and a non-robot geom.
    """
    total = np.zeros(6)
    local = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        r1, r2 = int(c.geom1) in robot.ids, int(c.geom2) in robot.ids
        if r1 == r2:
            continue
        mujoco.mj_contactForce(model, data, i, local)
        frame = c.frame.reshape(3, 3)  # rows: contact normal and tangents, world frame
        force = frame.T @ local[:3]  # force of geom1 on geom2... MuJoCo: on geom2 from geom1
        torque = frame.T @ local[3:]
        # mj_contactForce gives the force that geom1 exerts on geom2 along the normal that
        # points from geom1 to geom2; the robot's push on the scene keeps that sign if geom1
        # is the robot's.
        sign = 1.0 if r1 else -1.0
        f = sign * force
        total[:3] += f
        total[3:] += sign * torque + np.cross(c.pos - point, f)
    return total
