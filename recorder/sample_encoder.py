"""One sample's messages as CDR bytes, packed by precompiled layouts.

The same topics, order and bytes as :func:`recorder.messages.sample_messages` serialised by
``mcap_ros2``'s dynamic serialiser (tested), at a fraction of the cost: the dynamic path walked
the message definitions for about 15 messages a sample (about 0.3 ms of the 0.73 ms a sample
cost), the layouts here pack each in a few microseconds.
"""

from __future__ import annotations

from recorder.cdr_templates import CompressedImageEncoder, JointStateEncoder, StampedFloatsEncoder
from recorder.messages import ARM_NAMES, COMMAND_NAMES, JOINT_NAMES, encode_jpeg, progress_payload
from recorder.ros2_types import BASE_FRAME, CAMERA_TOPICS, Topic, optical_frame
from teleop.sample import Pose, Sample


class SampleEncoder:
    """Encoders for every per-sample topic except the scene's (``/tf``, camera infos)."""

    def __init__(self) -> None:
        self._images = {
            name: (topic, CompressedImageEncoder(optical_frame(name), "jpeg"))
            for name, (topic, _) in CAMERA_TOPICS.items()
        }
        self._joints = JointStateEncoder(BASE_FRAME, JOINT_NAMES)
        self._command = JointStateEncoder(BASE_FRAME, COMMAND_NAMES)
        self._arm = JointStateEncoder(BASE_FRAME, ARM_NAMES)
        self._pose = StampedFloatsEncoder(BASE_FRAME, 7)
        self._wrench = StampedFloatsEncoder(BASE_FRAME, 6)
        self._vector = StampedFloatsEncoder(BASE_FRAME, 3)

    def _pose_bytes(self, t: int, pose: Pose) -> bytes:
        return self._pose.encode(t, pose.position, pose.quaternion)

    def encode(self, sample: Sample, log_time: int, jpeg_quality: int = 90) -> list[tuple]:
        """(topic, payload bytes) of one sample stamped ``log_time`` (ns)."""
        t = log_time
        out: list[tuple[Topic, bytes]] = []
        if sample.images is not None:
            for name, (topic, encoder) in self._images.items():
                out.append(
                    (topic, encoder.encode(t, encode_jpeg(sample.images[name], jpeg_quality)))
                )
        command = [*sample.q_des, sample.gripper_command]
        out += [
            (Topic.JOINT_STATES, self._joints.encode(t, sample.q, sample.qd, sample.tau)),
            (Topic.JOINT_COMMAND, self._command.encode(t, command)),
            (Topic.POSE_DESIRED, self._pose_bytes(t, sample.pose_desired)),
            (Topic.POSE_EXECUTED, self._pose_bytes(t, sample.pose_executed)),
            (Topic.WRENCH_EXT, self._wrench.encode(t, sample.wrench_ext)),
            (Topic.TORQUE_EXT, self._arm.encode(t, effort=sample.tau_ext)),
            (Topic.CONTACT_WRENCH, self._wrench.encode(t, sample.contact_wrench)),
        ]
        if sample.leader is not None:
            leader = sample.leader
            out += [
                (Topic.LEADER_JOINT_STATES, self._arm.encode(t, leader.q, leader.qd)),
                (Topic.LEADER_FEEDBACK, self._arm.encode(t, effort=leader.feedback_torque)),
                (Topic.LEADER_HAND_WRENCH, self._wrench.encode(t, leader.hand_wrench)),
            ]
        if sample.shared is not None:
            shared = sample.shared
            out += [
                (Topic.POLICY_COMMAND, self._command.encode(t, shared.policy_command)),
                (Topic.OPERATOR_CORRECTION, self._command.encode(t, shared.correction)),
            ]
        if sample.disturbance is not None:
            out += [
                (Topic.DISTURBANCE, self._vector.encode(t, sample.disturbance.offset)),
                (Topic.DISTURBANCE_JOINTS, self._arm.encode(t, sample.disturbance.joints)),
            ]
        if sample.label is not None:
            out.append((Topic.OPERATOR_LABEL, self._command.encode(t, sample.label)))
        out.append((Topic.PROGRESS, progress_payload(sample)))
        return out
