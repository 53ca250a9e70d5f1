"""ROS 2 message definitions (full text, dependencies included) and the recorded topics.

Writing them as text lets ``mcap-ros2-support`` serialise CDR without a ROS installation, and
lets Foxglove, Rerun and ROS 2 tools decode the files.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

_SEP = "=" * 80

_TIME = "int32 sec\nuint32 nanosec"
_HEADER = "builtin_interfaces/Time stamp\nstring frame_id"
_VECTOR3 = "float64 x\nfloat64 y\nfloat64 z"
_POINT = "float64 x\nfloat64 y\nfloat64 z"
_QUATERNION = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w"


def _with_deps(main: str, *deps: tuple[str, str]) -> str:
    parts = [main]
    for name, text in deps:
        parts.append(f"{_SEP}\nMSG: {name}\n{text}")
    return "\n".join(parts)


_HEADER_DEPS = (("std_msgs/Header", _HEADER), ("builtin_interfaces/Time", _TIME))


class Ros2Type(StrEnum):
    COMPRESSED_IMAGE = "sensor_msgs/msg/CompressedImage"
    JOINT_STATE = "sensor_msgs/msg/JointState"
    POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
    WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"
    STRING = "std_msgs/msg/String"
    TF_MESSAGE = "tf2_msgs/msg/TFMessage"
    CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
    VECTOR3_STAMPED = "geometry_msgs/msg/Vector3Stamped"


MSGDEFS: dict[Ros2Type, str] = {
    Ros2Type.COMPRESSED_IMAGE: _with_deps(
        "std_msgs/Header header\nstring format\nuint8[] data", *_HEADER_DEPS
    ),
    Ros2Type.JOINT_STATE: _with_deps(
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort",
        *_HEADER_DEPS,
    ),
    Ros2Type.POSE_STAMPED: _with_deps(
        "std_msgs/Header header\ngeometry_msgs/Pose pose",
        *_HEADER_DEPS,
        (
            "geometry_msgs/Pose",
            "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
        ),
        ("geometry_msgs/Point", _POINT),
        ("geometry_msgs/Quaternion", _QUATERNION),
    ),
    Ros2Type.WRENCH_STAMPED: _with_deps(
        "std_msgs/Header header\ngeometry_msgs/Wrench wrench",
        *_HEADER_DEPS,
        ("geometry_msgs/Wrench", "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque"),
        ("geometry_msgs/Vector3", _VECTOR3),
    ),
    Ros2Type.VECTOR3_STAMPED: _with_deps(
        "std_msgs/Header header\ngeometry_msgs/Vector3 vector",
        *_HEADER_DEPS,
        ("geometry_msgs/Vector3", _VECTOR3),
    ),
    Ros2Type.STRING: "string data",
    Ros2Type.TF_MESSAGE: _with_deps(
        "geometry_msgs/TransformStamped[] transforms",
        (
            "geometry_msgs/TransformStamped",
            "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform",
        ),
        *_HEADER_DEPS,
        (
            "geometry_msgs/Transform",
            "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation",
        ),
        ("geometry_msgs/Vector3", _VECTOR3),
        ("geometry_msgs/Quaternion", _QUATERNION),
    ),
    Ros2Type.CAMERA_INFO: _with_deps(
        "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
        "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
        "uint32 binning_y\nsensor_msgs/RegionOfInterest roi",
        *_HEADER_DEPS,
        (
            "sensor_msgs/RegionOfInterest",
            "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify",
        ),
    ),
}

JSON_SCHEMA_NAME = "vtb/TaskProgress"
PROGRESS_JSON_SCHEMA = (
    '{"type": "object", "properties": {"phase": {"type": "string"}, '
    '"contact": {"type": "boolean"}, "loose": {"type": "boolean"}, '
    '"strict": {"type": "boolean"}, "cue": {"type": "number"}, '
    '"intervening": {"type": "boolean", "description": "shared control: the operator corrects"}, '
    '"sim_time": {"type": "number", "description": "s of simulation from the episode start"}}}'
)
EVENT_SCHEMA_NAME = "vtb/Event"
EVENT_JSON_SCHEMA = (
    '{"type": "object", "properties": {"kind": {"type": "string"}, '
    '"time": {"type": "number"}, "reason": {"type": "string"}}}'
)


class Topic(StrEnum):
    LEFT_IMAGE = "/camera/left/image/compressed"
    WRIST_IMAGE = "/camera/wrist/image/compressed"
    JOINT_STATES = "/follower/joint_states"
    JOINT_COMMAND = "/follower/joint_command"
    POSE_DESIRED = "/follower/ee_pose/desired"
    POSE_EXECUTED = "/follower/ee_pose/executed"
    WRENCH_EXT = "/follower/wrench_ext"
    TORQUE_EXT = "/follower/joint_torque_ext"
    LEADER_JOINT_STATES = "/leader/joint_states"
    LEADER_FEEDBACK = "/leader/feedback_torque"
    LEADER_HAND_WRENCH = "/leader/hand_wrench"
    CONTACT_WRENCH = "/sim/contact_wrench"
    PROGRESS = "/task/progress"
    POLICY_COMMAND = "/policy/command"
    OPERATOR_CORRECTION = "/operator/correction"
    EVENTS = "/follower/events"
    OPERATOR_LABEL = "/operator/label"
    DISTURBANCE = "/disturbance"
    DISTURBANCE_JOINTS = "/disturbance/joints"
    ROBOT_DESCRIPTION = "/robot_description"
    TF_STATIC = "/tf_static"
    TF = "/tf"
    LEFT_INFO = "/camera/left/camera_info"
    WRIST_INFO = "/camera/wrist/camera_info"


@dataclass(frozen=True)
class TopicSpec:
    topic: Topic
    schema: str
    """ROS 2 type name, or the JSON schema name."""
    required: bool
    """Every sample must carry it (the leader topics are absent when a policy drives)."""
    per_sample: bool = True
    """Written at every 30 Hz sample (events are written when they happen)."""
    lazy: bool = False
    """Its channel is registered with its first message, so files without it stay byte for
    byte as they were before the topic existed."""
    latched: bool = False
    """Written once, when recording starts (the robot description, the static transforms)."""


TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec(Topic.LEFT_IMAGE, Ros2Type.COMPRESSED_IMAGE, False),
    TopicSpec(Topic.WRIST_IMAGE, Ros2Type.COMPRESSED_IMAGE, False),
    TopicSpec(Topic.JOINT_STATES, Ros2Type.JOINT_STATE, True),
    TopicSpec(Topic.JOINT_COMMAND, Ros2Type.JOINT_STATE, True),
    TopicSpec(Topic.POSE_DESIRED, Ros2Type.POSE_STAMPED, True),
    TopicSpec(Topic.POSE_EXECUTED, Ros2Type.POSE_STAMPED, True),
    TopicSpec(Topic.WRENCH_EXT, Ros2Type.WRENCH_STAMPED, True),
    TopicSpec(Topic.TORQUE_EXT, Ros2Type.JOINT_STATE, True),
    TopicSpec(Topic.LEADER_JOINT_STATES, Ros2Type.JOINT_STATE, False),
    TopicSpec(Topic.LEADER_FEEDBACK, Ros2Type.JOINT_STATE, False),
    TopicSpec(Topic.LEADER_HAND_WRENCH, Ros2Type.WRENCH_STAMPED, False),
    TopicSpec(Topic.CONTACT_WRENCH, Ros2Type.WRENCH_STAMPED, True),
    TopicSpec(Topic.PROGRESS, JSON_SCHEMA_NAME, True),
    TopicSpec(Topic.POLICY_COMMAND, Ros2Type.JOINT_STATE, False),
    TopicSpec(Topic.OPERATOR_CORRECTION, Ros2Type.JOINT_STATE, False),
    TopicSpec(Topic.EVENTS, EVENT_SCHEMA_NAME, False, per_sample=False),
    TopicSpec(Topic.DISTURBANCE, Ros2Type.VECTOR3_STAMPED, False, lazy=True),
    TopicSpec(Topic.DISTURBANCE_JOINTS, Ros2Type.JOINT_STATE, False, lazy=True),
    TopicSpec(Topic.OPERATOR_LABEL, Ros2Type.JOINT_STATE, False, lazy=True),
    TopicSpec(Topic.ROBOT_DESCRIPTION, Ros2Type.STRING, False, per_sample=False, latched=True),
    TopicSpec(Topic.TF_STATIC, Ros2Type.TF_MESSAGE, False, per_sample=False, latched=True),
    TopicSpec(Topic.TF, Ros2Type.TF_MESSAGE, False),
    TopicSpec(Topic.LEFT_INFO, Ros2Type.CAMERA_INFO, False),
    TopicSpec(Topic.WRIST_INFO, Ros2Type.CAMERA_INFO, False),
)
"""Topics not ``required`` are absent from some files: the leader's when a policy drives, the
policy command and operator correction outside shared control, the
cameras' without rendering, and the robot description, transforms and camera infos in files
recorded before they existed."""
SHARED_CONTROL_TOPICS = frozenset({Topic.POLICY_COMMAND.value, Topic.OPERATOR_CORRECTION.value})
"""Written only when a policy and the operator share control (``vtb record-policy``)."""
DISTURBANCE_TOPICS = frozenset({Topic.DISTURBANCE, Topic.DISTURBANCE_JOINTS})
"""Written only in disturbed demonstrations (``vtb record --disturb``), whose channels carry the
SPEC in their metadata (``spec``): the injected tool offset (m, base frame) and the joint offset
(rad) the follower added to ``/follower/joint_command``, the operator's own command."""
SPEC_BY_TOPIC: dict[str, TopicSpec] = {spec.topic.value: spec for spec in TOPICS}

BASE_FRAME = "panda_link0"
"""frame_id of poses and wrenches: the robot base (the world origin here)."""
CAMERA_TOPICS: dict[str, tuple[Topic, Topic]] = {
    "left": (Topic.LEFT_IMAGE, Topic.LEFT_INFO),
    "wrist": (Topic.WRIST_IMAGE, Topic.WRIST_INFO),
}
"""Camera name -> (image topic, camera info topic)."""


def optical_frame(camera: str) -> str:
    """frame_id of a camera's images and camera info: x right, y down, z along the view."""
    return f"{camera}_camera_optical_frame"
