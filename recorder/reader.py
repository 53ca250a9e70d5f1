"""The one entry point for reading whole episodes: every topic, validated and aligned on the
30 Hz grid, as a :class:`RecordedEpisode`.

``read_episode`` accepts complete and damaged files (``*.mcap`` and ``*.mcap.partial``). It
raises :class:`~core.errors.InputFileError` naming the file and the problem for a file that is
not MCAP, missing channels, a wrong schema, gaps, non-monotonic times, NaNs or a wrong rate.
Log times are wall-clock stamps (:mod:`recorder.clock`); ``time`` is simulation seconds from 0.
A tool that needs a few topics reads them through :func:`recorder.aligned_channels.read_channels`,
the same reading path with a topic selection.
"""

from __future__ import annotations

from pathlib import Path

from core.errors import InputFileError
from recorder.aligned_channels import IMAGE_TOPICS, UNREAD_TOPICS, read_channels
from recorder.recorded_episode import RecordedEpisode
from recorder.ros2_types import Topic

EPISODE_TOPICS = frozenset(set(Topic) - UNREAD_TOPICS - IMAGE_TOPICS)
"""What :func:`read_episode` decodes without images: every topic a :class:`RecordedEpisode`
holds."""
_CAMERAS = ((Topic.LEFT_IMAGE, "left"), (Topic.WRIST_IMAGE, "wrist"))


def read_episode(path: str | Path, *, images: bool = True) -> RecordedEpisode:
    """Open, validate and align one episode file; ``images=False`` skips the JPEG payloads."""
    ch = read_channels(path, EPISODE_TOPICS | (IMAGE_TOPICS if images else frozenset()))
    fields = dict(
        q=ch.joints(Topic.JOINT_STATES, "position", 9),
        qd=ch.joints(Topic.JOINT_STATES, "velocity", 9),
        tau=ch.joints(Topic.JOINT_STATES, "effort", 9),
        pose_desired=ch.pose(Topic.POSE_DESIRED),
        pose_executed=ch.pose(Topic.POSE_EXECUTED),
        wrench_ext=ch.wrench(Topic.WRENCH_EXT),
        tau_ext=ch.joints(Topic.TORQUE_EXT, "effort", 7),
        contact_wrench=ch.wrench(Topic.CONTACT_WRENCH),
        phase=ch.phases(),
        contact=ch.flags("contact"),
        loose=ch.flags("loose"),
        strict=ch.flags("strict"),
        cue=ch.cue(),
    )
    cmd = ch.joints(Topic.JOINT_COMMAND, "position", 8)
    fields.update(q_des=cmd[:, :7], gripper_command=cmd[:, 7])
    if ch.has(Topic.LEADER_JOINT_STATES):  # absent when a policy drives
        fields.update(
            leader_q=ch.joints(Topic.LEADER_JOINT_STATES, "position", 7),
            leader_qd=ch.joints(Topic.LEADER_JOINT_STATES, "velocity", 7),
            feedback_torque=ch.joints(Topic.LEADER_FEEDBACK, "effort", 7),
            hand_wrench=ch.wrench(Topic.LEADER_HAND_WRENCH),
        )
    if ch.has(Topic.POLICY_COMMAND):  # shared control only
        fields.update(
            policy_command=ch.joints(Topic.POLICY_COMMAND, "position", 8),
            correction=ch.joints(Topic.OPERATOR_CORRECTION, "position", 8),
            intervening=ch.flags("intervening"),
        )
    if ch.has(Topic.DISTURBANCE):  # disturbed demonstrations only
        fields.update(
            disturbance=ch.vector(Topic.DISTURBANCE),
            disturbance_joints=ch.joints(Topic.DISTURBANCE_JOINTS, "position", 7),
        )
    if ch.has(Topic.OPERATOR_LABEL):  # shadow labels only
        fields["label"] = ch.joints(Topic.OPERATOR_LABEL, "position", 8)
    cameras = {
        name: [bytes(m.data) for m in ch.rows(topic)]
        for topic, name in _CAMERAS
        if images and ch.has(topic)
    }
    return RecordedEpisode(
        path=ch.path,
        complete=ch.complete,
        header=ch.header,
        outcome=ch.outcome,
        time=ch.time,
        images=cameras,
        events=list(ch.events),
        **fields,
    )


def episode_files(
    paths: list[str | Path], *, include_partial: bool = True, require: bool = False
) -> list[Path]:
    """Expand files and folders into episode files (``*.mcap``, and ``*.mcap.partial``);
    with ``require``, a folder holding none is refused (one error naming it)."""
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = sorted(p.glob("*.mcap"))
            if include_partial:
                found += sorted(p.glob("*.mcap.partial"))
            if require and not found:
                kinds = "*.mcap or *.mcap.partial" if include_partial else "*.mcap"
                raise InputFileError(p, f"no episode files ({kinds}) in this folder")
            out += sorted(found)
        elif p.exists():
            out.append(p)
        else:
            raise InputFileError(p, "no such file or folder")
    return out
