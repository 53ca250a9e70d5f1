"""Turn a teleop :class:`~teleop.sample.Sample` into ROS 2 message payloads, topic by topic."""

from __future__ import annotations

import json
from typing import Any

import cv2
import numpy as np

from recorder.ros2_types import BASE_FRAME, Topic
from teleop.panda_model import ARM_JOINTS, FINGER_JOINTS
from teleop.sample import Pose, Sample

JOINT_NAMES = [*ARM_JOINTS, *FINGER_JOINTS]
COMMAND_NAMES = [*ARM_JOINTS, "gripper"]
ARM_NAMES = list(ARM_JOINTS)


def stamp(time: float) -> dict[str, int]:
    ns = int(round(time * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _header(time: float, frame: str = BASE_FRAME) -> dict[str, Any]:
    return {"stamp": stamp(time), "frame_id": frame}


def _joints(time, names, position=(), velocity=(), effort=()) -> dict[str, Any]:
    return {
        "header": _header(time),
        "name": names,
        "position": [float(v) for v in position],
        "velocity": [float(v) for v in velocity],
        "effort": [float(v) for v in effort],
    }


def _pose(time: float, pose: Pose) -> dict[str, Any]:
    p, q = pose.position, pose.quaternion
    return {
        "header": _header(time),
        "pose": {
            "position": {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])},
            "orientation": {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])},
        },
    }


def _wrench(time: float, w: np.ndarray) -> dict[str, Any]:
    return {
        "header": _header(time),
        "wrench": {
            "force": {"x": float(w[0]), "y": float(w[1]), "z": float(w[2])},
            "torque": {"x": float(w[3]), "y": float(w[4]), "z": float(w[5])},
        },
    }


def encode_jpeg(rgb: np.ndarray, quality: int) -> bytes:
    ok, buf = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise ValueError("JPEG encoding failed")
    return buf.tobytes()


def sample_messages(sample: Sample, jpeg_quality: int = 90) -> list[tuple[Topic, Any]]:
    """All payloads of one sample: ROS 2 messages as dicts, JSON topics as bytes."""
    t = sample.time
    out: list[tuple[Topic, Any]] = []
    if sample.images is not None:
        for topic, name in ((Topic.LEFT_IMAGE, "left"), (Topic.WRIST_IMAGE, "wrist")):
            data = encode_jpeg(sample.images[name], jpeg_quality)
            out.append((topic, {"header": _header(t, name), "format": "jpeg", "data": data}))
    out += [
        (Topic.JOINT_STATES, _joints(t, JOINT_NAMES, sample.q, sample.qd, sample.tau)),
        (Topic.JOINT_COMMAND, _joints(t, COMMAND_NAMES, [*sample.q_des, sample.gripper_command])),
        (Topic.POSE_DESIRED, _pose(t, sample.pose_desired)),
        (Topic.POSE_EXECUTED, _pose(t, sample.pose_executed)),
        (Topic.WRENCH_EXT, _wrench(t, sample.wrench_ext)),
        (Topic.TORQUE_EXT, _joints(t, ARM_NAMES, effort=sample.tau_ext)),
        (Topic.CONTACT_WRENCH, _wrench(t, sample.contact_wrench)),
    ]
    if sample.leader is not None:
        leader = sample.leader
        out += [
            (Topic.LEADER_JOINT_STATES, _joints(t, ARM_NAMES, leader.q, leader.qd)),
            (Topic.LEADER_FEEDBACK, _joints(t, ARM_NAMES, effort=leader.feedback_torque)),
            (Topic.LEADER_HAND_WRENCH, _wrench(t, leader.hand_wrench)),
        ]
    progress = sample.progress
    out.append(
        (
            Topic.PROGRESS,
            json.dumps(
                {
                    "phase": sample.phase,
                    "contact": progress.contact,
                    "loose": progress.loose,
                    "strict": progress.strict,
                    "cue": round(progress.phase_cue, 6),
                }
            ).encode(),
        )
    )
    return out
