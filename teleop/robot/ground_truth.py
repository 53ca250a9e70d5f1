"""The simulator's true contact wrench on the robot: for validation only, never for control."""

from __future__ import annotations

import mujoco
import numpy as np
from numba import njit

from teleop.robot.geoms import RobotGeoms


def contact_wrench(
    model: mujoco.MjModel, data: mujoco.MjData, robot: RobotGeoms, point: np.ndarray
) -> np.ndarray:
    """Franka-sign wrench (6,) at ``point`` (3,), base frame: what the robot exerts on the scene.

    Sums ``mj_contactForce`` over every contact between a robot geom and a non-robot geom.
    """
    total = np.zeros(6)
    contacts = data.contact  # whole arrays: a struct view per contact costs about 1 us each
    ids = robot.ids
    pairs = contacts.geom.tolist()
    rows = [i for i, (g1, g2) in enumerate(pairs) if (g1 in ids) != (g2 in ids)]
    if not rows:
        return total
    local = np.empty((len(rows), 6))
    for k, i in enumerate(rows):
        mujoco.mj_contactForce(model, data, i, local[k])
    sign = np.array([1.0 if pairs[i][0] in ids else -1.0 for i in rows])
    return _sum_wrenches(local, contacts.frame[rows], contacts.pos[rows], sign, point)


@njit(cache=True)
def _sum_wrenches(
    local: np.ndarray,
    frames: np.ndarray,
    positions: np.ndarray,
    sign: np.ndarray,
    point: np.ndarray,
) -> np.ndarray:
    """Sum of contact wrenches (6,) at ``point``: ``local`` (k, 6) in each contact frame
    (``frames`` (k, 9), rows: the normal and two tangents, world frame), at ``positions`` (k, 3).
    ``sign`` (k,): +1 where geom1 is the robot's. The contact force acts on geom2, along the
    normal from geom1 to geom2: it is the robot's push on the scene when geom1 is the robot's
    (the tests check this sign against the observer's estimate)."""
    total = np.zeros(6)
    f = np.empty(3)
    for c in range(local.shape[0]):
        for i in range(3):  # frame^T @ local: contact frame -> world
            f[i] = sign[c] * (
                frames[c, i] * local[c, 0]
                + frames[c, 3 + i] * local[c, 1]
                + frames[c, 6 + i] * local[c, 2]
            )
            torque = sign[c] * (
                frames[c, i] * local[c, 3]
                + frames[c, 3 + i] * local[c, 4]
                + frames[c, 6 + i] * local[c, 5]
            )
            total[i] += f[i]
            total[3 + i] += torque
        a0, a1, a2 = (
            positions[c, 0] - point[0],
            positions[c, 1] - point[1],
            positions[c, 2] - point[2],
        )
        total[3] += a1 * f[2] - a2 * f[1]
        total[4] += a2 * f[0] - a0 * f[2]
        total[5] += a0 * f[1] - a1 * f[0]
    return total
