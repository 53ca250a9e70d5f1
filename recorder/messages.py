"""Turn a teleop :class:`~teleop.sample.Sample` into ROS 2 message payloads, topic by topic."""

from __future__ import annotations

import json
from typing import Any

import cv2
import numpy as np

from recorder.ros2_types import BASE_FRAME, CAMERA_TOPICS, Topic, optical_frame
from teleop.robot.panda_model import ARM_JOINTS, FINGER_JOINTS
from teleop.sample import Pose, Sample

JOINT_NAMES = [*ARM_JOINTS, *FINGER_JOINTS]
COMMAND_NAMES = [*ARM_JOINTS, "gripper"]
ARM_NAMES = list(ARM_JOINTS)


def stamp(ns: int) -> dict[str, int]:
    """builtin_interfaces/Time of a log time in ns."""
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _header(ns: int, frame: str = BASE_FRAME) -> dict[str, Any]:
    return {"stamp": stamp(ns), "frame_id": frame}


def _joints(ns: int, names, position=(), velocity=(), effort=()) -> dict[str, Any]:
    return {
        "header": _header(ns),
        "name": names,
        "position": [float(v) for v in position],
        "velocity": [float(v) for v in velocity],
        "effort": [float(v) for v in effort],
    }


def _pose(ns: int, pose: Pose) -> dict[str, Any]:
    p, q = pose.position, pose.quaternion
    return {
        "header": _header(ns),
        "pose": {
            "position": {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])},
            "orientation": {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])},
        },
    }


def _wrench(ns: int, w: np.ndarray) -> dict[str, Any]:
    return {
        "header": _header(ns),
        "wrench": {
            "force": {"x": float(w[0]), "y": float(w[1]), "z": float(w[2])},
            "torque": {"x": float(w[3]), "y": float(w[4]), "z": float(w[5])},
        },
    }


def encode_jpeg(rgb: np.ndarray, quality: int) -> bytes:
    """JPEG of an RGB (H, W, 3) uint8 image. The channel swap is a contiguous copy first:
    OpenCV encodes a reversed-stride view about four times slower (0.48 against 0.14 ms)."""
    bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise ValueError("JPEG encoding failed")
    return buf.tobytes()


def sample_messages(
    sample: Sample, log_time: int, jpeg_quality: int = 90
) -> list[tuple[Topic, Any]]:
    """All payloads of one sample stamped ``log_time`` (ns, see :mod:`recorder.clock`): ROS 2
    messages as dicts, JSON topics as bytes."""
    t = log_time
    out: list[tuple[Topic, Any]] = []
    if sample.images is not None:
        for name, (topic, _) in CAMERA_TOPICS.items():
            data = encode_jpeg(sample.images[name], jpeg_quality)
            header = _header(t, optical_frame(name))
            out.append((topic, {"header": header, "format": "jpeg", "data": data}))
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
    if sample.shared is not None:
        shared = sample.shared
        out += [
            (Topic.POLICY_COMMAND, _joints(t, COMMAND_NAMES, shared.policy_command)),
            (Topic.OPERATOR_CORRECTION, _joints(t, COMMAND_NAMES, shared.correction)),
        ]
    if sample.disturbance is not None:
        x, y, z = (float(v) for v in sample.disturbance.offset)
        out += [
            (Topic.DISTURBANCE, {"header": _header(t), "vector": {"x": x, "y": y, "z": z}}),
            (Topic.DISTURBANCE_JOINTS, _joints(t, ARM_NAMES, sample.disturbance.joints)),
        ]
    if sample.label is not None:
        out.append((Topic.OPERATOR_LABEL, _joints(t, COMMAND_NAMES, sample.label)))
    out.append((Topic.PROGRESS, progress_payload(sample)))
    return out


def progress_payload(sample: Sample) -> bytes:
    """The ``/task/progress`` JSON of one sample."""
    progress = sample.progress
    status = {
        "phase": sample.phase,
        "contact": progress.contact,
        "loose": progress.loose,
        "strict": progress.strict,
        "cue": round(progress.phase_cue, 6),
        "sim_time": round(sample.time, 9),
    }
    if sample.shared is not None:
        status["intervening"] = bool(sample.shared.intervening)
    return json.dumps(status).encode()
