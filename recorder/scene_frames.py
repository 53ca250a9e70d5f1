"""Where the robot, the cameras and the objects are: the TF tree and camera models of an episode.

The tree's root is ``panda_link0`` (the world origin, z up). URDF joints give the robot's links:
the fixed ones (``panda_link8``, ``panda_hand``, ``panda_hand_tcp``, ``tool``) go to
``/tf_static``, the 7 arm joints and the 2 fingers to ``/tf`` from the measured joints at every
sample. The fixed camera's optical frame and the objects' *visible* placement (``bottle``,
``board``, ``socket``, ``switch`` at the visible x, y on the table top; never a hidden parameter)
go to ``/tf_static``; the wrist camera's optical frame rides on ``panda_hand`` and is repeated in
``/tf`` at every sample. Camera poses and fields of view are read from the compiled MuJoCo model;
an optical frame is MuJoCo's camera frame turned half a turn about x (x right, y down, z along
the view, the ROS convention).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from recorder.robot_description import JointKind, UrdfJoint, robot_description, urdf_joints
from recorder.ros2_types import BASE_FRAME, optical_frame
from teleop.robot.panda_model import ARM_JOINTS, FINGER_JOINTS, ToolSpec
from teleop.scene import CAMERAS, TABLE_TOP

Quat = tuple[float, float, float, float]
Vec = tuple[float, float, float]
TO_OPTICAL: Quat = (1.0, 0.0, 0.0, 0.0)
"""Half a turn about x (x y z w): MuJoCo camera frame (y up, looks along -z) -> optical frame."""


def qmul(a: Quat, b: Quat) -> Quat:
    """Hamilton product of two x y z w quaternions (rotation a, then b in a's frame)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rotate(q: Quat, v: Vec) -> Vec:
    """``v`` rotated by the unit quaternion ``q`` (x y z w)."""
    x, y, z, _ = qmul(qmul(q, (*v, 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return x, y, z


@dataclass(frozen=True)
class Transform:
    """The pose of ``child`` in ``parent``: translation in m, rotation x y z w."""

    parent: str
    child: str
    translation: Vec
    rotation: Quat

    def values(self) -> tuple[float, ...]:
        return (*self.translation, *self.rotation)


@dataclass(frozen=True)
class CameraModel:
    """An ideal pinhole: MuJoCo's symmetric frustum, square pixels, no distortion."""

    name: str
    frame: str
    width: int
    height: int
    fovy: float
    """deg, MuJoCo's vertical field of view across the image height."""

    @property
    def focal(self) -> float:
        """Pixels: fx = fy = (height / 2) / tan(fovy / 2)."""
        return 0.5 * self.height / math.tan(math.radians(self.fovy) / 2.0)

    def k(self) -> list[float]:
        """The 3x3 intrinsics, row-major; principal point at the image centre, (W-1)/2,
        (H-1)/2, in the pixel-centre convention of OpenCV and ROS."""
        f, cx, cy = self.focal, (self.width - 1) / 2.0, (self.height - 1) / 2.0
        return [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0]

    def camera_info(self, stamp: dict[str, int]) -> dict:
        """``sensor_msgs/msg/CameraInfo`` as a dict for the serialiser."""
        k = self.k()
        return {
            "header": {"stamp": stamp, "frame_id": self.frame},
            "height": self.height,
            "width": self.width,
            "distortion_model": "plumb_bob",
            "d": [0.0] * 5,
            "k": k,
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [*k[0:3], 0.0, *k[3:6], 0.0, *k[6:9], 0.0],
            "binning_x": 0,
            "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
        }


def _joint_transform(joint: UrdfJoint, q: float) -> Transform:
    if joint.kind is JointKind.REVOLUTE:
        s, c = math.sin(q / 2.0), math.cos(q / 2.0)
        ax, ay, az = joint.axis
        return Transform(
            joint.parent, joint.child, joint.xyz, qmul(joint.quat, (ax * s, ay * s, az * s, c))
        )
    if joint.kind is JointKind.PRISMATIC:
        dx, dy, dz = rotate(joint.quat, tuple(q * a for a in joint.axis))
        x, y, z = joint.xyz
        return Transform(joint.parent, joint.child, (x + dx, y + dy, z + dz), joint.quat)
    return Transform(joint.parent, joint.child, joint.xyz, joint.quat)


def _mujoco_quat(wxyz) -> Quat:
    w, x, y, z = (float(v) for v in wxyz)
    return x, y, z, w


@dataclass(frozen=True)
class SceneFrames:
    """Everything the recorder writes once, and how to place the robot at each sample."""

    description: str
    """The URDF with the held tool (``/robot_description``)."""
    static: tuple[Transform, ...]
    """``/tf_static``."""
    moving: tuple[UrdfJoint, ...]
    """The arm joints then the fingers, in the order of the measured joint vector."""
    wrist_mount: Transform
    """``panda_hand`` -> the wrist camera's optical frame (fixed, written at every sample)."""
    cameras: dict[str, CameraModel]

    def dynamic(self, q: np.ndarray) -> list[Transform]:
        """``/tf`` for measured joints ``q`` (9,): rad for the arm, m per finger."""
        out = [_joint_transform(j, float(v)) for j, v in zip(self.moving, q, strict=True)]
        out.append(self.wrist_mount)
        return out

    @property
    def dynamic_frames(self) -> list[tuple[str, str]]:
        return [(j.parent, j.child) for j in self.moving] + [
            (self.wrist_mount.parent, self.wrist_mount.child)
        ]


def _camera_transform(model: mujoco.MjModel, name: str, parent: str) -> Transform:
    cam = model.camera(name)
    rotation = qmul(_mujoco_quat(cam.quat), TO_OPTICAL)
    return Transform(parent, optical_frame(name), tuple(float(v) for v in cam.pos), rotation)


def object_frames(visible: dict[str, float]) -> list[Transform]:
    """One frame per object whose visible ``NAME_x`` and ``NAME_y`` are known, on the table."""
    names = sorted(k[:-2] for k in visible if k.endswith("_x") and f"{k[:-2]}_y" in visible)
    return [
        Transform(
            BASE_FRAME,
            name,
            (float(visible[f"{name}_x"]), float(visible[f"{name}_y"]), TABLE_TOP),
            (0.0, 0.0, 0.0, 1.0),
        )
        for name in names
    ]


def scene_frames(
    model: mujoco.MjModel, tool: ToolSpec, visible: dict[str, float], width: int, height: int
) -> SceneFrames:
    """The frames of an episode's scene (``model`` compiled from ``teleop.scene.scene_spec``)."""
    text = robot_description(tool)
    joints = {j.name: j for j in urdf_joints(text)}
    moving = tuple(joints[name] for name in (*ARM_JOINTS, *FINGER_JOINTS))
    fixed = [_joint_transform(j, 0.0) for j in joints.values() if j.kind is JointKind.FIXED]
    left, wrist = CAMERAS
    wrist_body = model.body(int(model.camera(wrist).bodyid[0])).name
    if model.camera(left).bodyid[0] != 0 or wrist_body not in {j.child for j in joints.values()}:
        raise ValueError(f"cameras must be on the world ({left}) and a robot link ({wrist})")
    cameras = {
        name: CameraModel(
            name, optical_frame(name), width, height, float(model.camera(name).fovy[0])
        )
        for name in CAMERAS
    }
    return SceneFrames(
        description=text,
        static=(
            *fixed,
            _camera_transform(model, left, BASE_FRAME),
            *object_frames(visible),
        ),
        moving=moving,
        wrist_mount=_camera_transform(model, wrist, wrist_body),
        cameras=cameras,
    )
