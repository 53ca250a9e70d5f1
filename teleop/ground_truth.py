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
        force = frame.T @ local[:3]
        torque = frame.T @ local[3:]
        # The contact force acts on geom2, along the normal from geom1 to geom2: it is the
        # robot's push on the scene when geom1 is the robot's (the tests check this sign
        # against the observer's estimate).
        sign = 1.0 if r1 else -1.0
        f = sign * force
        total[:3] += f
        total[3:] += sign * torque + np.cross(c.pos - point, f)
    return total
