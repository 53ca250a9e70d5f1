"""Log recorded episodes into a Rerun recording, in bulk with ``send_columns``."""

from __future__ import annotations

import json

import numpy as np
import rerun as rr

from recorder.recorded_episode import RecordedEpisode
from viewer.markers import episode_markers
from viewer.profiles import z_profile

TIMELINE = "time"
"""Duration timeline: seconds since the start of each episode."""
WALL_TIMELINE = "message_log_time"
"""Timestamp timeline: the recording's own log times (wall-clock start + simulation time), the
timeline Rerun's MCAP importer uses too."""


def _indexes(episode: RecordedEpisode, seconds) -> list[rr.TimeColumn]:
    """Both timelines at ``seconds`` (s of simulation time); the timestamp one only when the
    file records its start."""
    seconds = np.asarray(seconds, dtype=float)
    out = [rr.TimeColumn(TIMELINE, duration=seconds)]
    start = episode.header.start_time_ns if episode.header is not None else 0
    if start:
        ns = start + np.round(seconds * 1e9).astype(np.int64)
        out.append(rr.TimeColumn(WALL_TIMELINE, timestamp=ns.astype("datetime64[ns]")))
    return out


def episode_root(episode: RecordedEpisode) -> str:
    return f"episodes/{episode.episode_id}"


def _metadata_markdown(episode: RecordedEpisode) -> str:
    lines = [f"# {episode.episode_id}", ""]
    h, o = episode.header, episode.outcome
    lines.append(f"- file: `{episode.path}`")
    lines.append(f"- complete: {episode.complete}")
    if h is not None:
        lines += [
            f"- task: {h.task}",
            f"- instruction: {h.instruction}",
            f"- seed: {h.seed}",
            f"- source: {h.source}",
            f"- visible: `{json.dumps(h.visible)}`",
            f"- hidden: `{json.dumps(h.hidden)}`",
            f"- versions: `{json.dumps(h.versions)}`",
        ]
        if h.disturbance:
            lines.append(f"- disturbance: `{h.disturbance}`")
    if o is not None:
        lines += [
            f"- success strict / loose: {o.success_strict} / {o.success_loose}",
            f"- duration: {o.duration:.2f} s",
            f"- peak force: {o.peak_force:.1f} N",
            f"- reflex: {o.reflex or 'none'}",
        ]
    return "\n".join(lines)


def log_episode(rec: rr.RecordingStream, episode: RecordedEpisode) -> str:
    """Log every entity of one episode under ``episodes/ID``; returns that root."""
    root = episode_root(episode)
    times = _indexes(episode, episode.time)

    def scalars(path: str, values: np.ndarray) -> None:
        rec.send_columns(
            f"{root}/{path}",
            indexes=times,
            columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
        )

    profile = z_profile(episode)
    scalars("force/fz_est", profile.force_est)
    scalars("force/fz_true", profile.force_true)
    scalars("pose/z_desired", profile.z_desired)
    scalars("pose/z_executed", profile.z_executed)
    scalars("pose/z_offset", profile.offset)
    scalars("wrench_ext", episode.wrench_ext)
    scalars("joints/q", episode.q[:, :7])
    scalars("joints/q_des", episode.q_des)
    scalars("joints/tau_ext", episode.tau_ext)
    scalars("gripper/command", episode.gripper_command)
    if episode.feedback_torque is not None:
        scalars("leader/feedback_torque", episode.feedback_torque)
    if episode.policy_command is not None and episode.intervening is not None:
        # Shared control: the policy's own command against what the follower tracked.
        scalars("shared/policy_command", episode.policy_command[:, :7])
        scalars("shared/corrected_command", episode.q_des)
        scalars("shared/intervening", episode.intervening.astype(float))
    if episode.disturbance is not None:
        # A disturbed demonstration: the tool offset the follower was pushed by, m.
        scalars("disturbance/offset", episode.disturbance)
    scalars("task/cue", episode.cue)
    scalars("task/contact", episode.contact.astype(float))
    for name, frames in episode.images.items():
        rec.send_columns(
            f"{root}/cameras/{name}",
            indexes=times,
            columns=rr.EncodedImage.columns(blob=frames, media_type=["image/jpeg"] * len(frames)),
        )
    for which, poses in (("desired", episode.pose_desired), ("executed", episode.pose_executed)):
        rec.send_columns(
            f"{root}/scene/tool_{which}",
            indexes=times,
            columns=rr.Transform3D.columns(translation=poses[:, :3], quaternion=poses[:, 3:]),
        )
        color = [255, 170, 0] if which == "desired" else [0, 170, 255]
        rec.log(
            f"{root}/scene/path_{which}",
            rr.LineStrips3D([poses[:, :3]], colors=[color]),
            static=True,
        )
    markers = episode_markers(episode)
    if markers:
        rec.send_columns(
            f"{root}/events",
            indexes=_indexes(episode, [m.time for m in markers]),
            columns=rr.TextLog.columns(
                text=[m.text for m in markers], level=[m.level for m in markers]
            ),
        )
    rec.log(
        f"{root}/metadata",
        rr.TextDocument(_metadata_markdown(episode), media_type="text/markdown"),
        static=True,
    )
    return root
