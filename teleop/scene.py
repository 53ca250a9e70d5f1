"""The shared scene: the follower Panda on a table, lights and the two cameras."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.robot.panda_model import HAND_BODY, ToolSpec, panda_spec

TABLE_TOP = 0.0
"""m, height of the table surface; the robot base stands on it at the origin."""
CAMERAS: tuple[str, str] = ("left", "wrist")


def _look_at_quat(eye: np.ndarray, target: np.ndarray) -> list[float]:
    """Quaternion (w x y z) of a MuJoCo camera at ``eye`` looking at ``target`` (z up)."""
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([right, up, back]).flatten())
    return quat.tolist()


def scene_spec(tool: ToolSpec, offscreen: tuple[int, int] = (1280, 960)) -> mujoco.MjSpec:
    """Follower scene without task objects: robot, table, light, cameras ``left`` and ``wrist``.

    ``offscreen`` (width, height), px: the offscreen framebuffer, at least the largest image
    rendered from it. llvmpipe clears all of it for every frame: both 224x224 cameras took
    2.2 ms in a 224x224 buffer against 2.8 ms in a 1280x960 one, for the same pixels.
    """
    spec = panda_spec(tool, collide=True)
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = 0
    spec.visual.global_.offwidth, spec.visual.global_.offheight = offscreen
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    world = spec.worldbody
    world.add_light(pos=[0.5, 0.0, 1.5], dir=[0.0, 0.0, -1.0], castshadow=False)
    world.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.6, 0.7, 0.02],
        pos=[0.35, 0.0, TABLE_TOP - 0.02],
        rgba=[0.55, 0.42, 0.3, 1.0],
        contype=1,
        conaffinity=1,
    )
    eye, target = np.array([0.55, 0.75, 0.55]), np.array([0.5, 0.0, 0.05])
    world.add_camera(name="left", pos=eye.tolist(), quat=_look_at_quat(eye, target), fovy=55.0)
    # The wrist camera looks along the hand's z axis (MuJoCo cameras look along their -z).
    spec.body(HAND_BODY).add_camera(
        name="wrist", pos=[0.06, 0.0, 0.02], quat=[0.0, 1.0, 0.0, 0.0], fovy=75.0
    )
    return spec
