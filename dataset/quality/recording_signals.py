"""An episode's signals from its recording: only the topics the metrics use are decoded."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from dataset.operator_column import operator_label
from dataset.quality.signals import EpisodeSignals, SourceKind
from recorder.aligned_channels import AlignedChannels, read_channels
from recorder.ros2_types import Topic

REFLEX_EVENT = "safety_reflex"
"""The event kind the recorder writes when the safety reflex trips."""
METRIC_TOPICS = frozenset(
    {Topic.WRENCH_EXT, Topic.POSE_DESIRED, Topic.POSE_EXECUTED, Topic.PROGRESS, Topic.DISTURBANCE}
)
"""The estimated force, the two tool points, the completion cue and outcome flags, the injected
offset (events and metadata are always read). The joints, torques, true contact wrench, leader,
cameras and transforms are checked but never decoded."""


def from_channels(ch: AlignedChannels) -> EpisodeSignals:
    """The signals of a read episode; ``ch`` must hold :data:`METRIC_TOPICS`."""
    header, outcome = ch.header, ch.outcome
    span = float(ch.time[-1] - ch.time[0]) + (1.0 / 30.0) if len(ch) else 0.0
    return EpisodeSignals(
        episode_id=header.episode_id if header is not None else ch.path.stem,
        source=SourceKind.RECORDING,
        file=str(ch.path),
        index=None,
        task=header.task if header is not None else None,
        time=ch.time,
        wrench=ch.wrench(Topic.WRENCH_EXT),
        desired=ch.pose(Topic.POSE_DESIRED)[:, :3],
        executed=ch.pose(Topic.POSE_EXECUTED)[:, :3],
        operator=operator_label(header),
        strict=outcome.success_strict if outcome else bool(ch.flags("strict").any()),
        loose=outcome.success_loose if outcome else bool(ch.flags("loose").any()),
        complete=ch.complete,
        duration=outcome.duration if outcome else span,
        disturbance_spec=header.disturbance if header is not None else None,
        disturbance=ch.vector(Topic.DISTURBANCE) if ch.has(Topic.DISTURBANCE) else None,
        cue=ch.cue(),
        reflex_events=sum(e.kind == REFLEX_EVENT for e in ch.events),
        hidden=dict(header.hidden) if header is not None else None,
        visible=dict(header.visible) if header is not None else None,
    )


def from_recording(path: str | Path, topics: Iterable[Topic] = METRIC_TOPICS) -> EpisodeSignals:
    """Read one ``.mcap`` (or ``.mcap.partial``); InputFileError names a damaged file.
    ``topics`` (a superset of :data:`METRIC_TOPICS`) widens what is decoded: the benchmark and
    the tests read everything this way to compare."""
    return from_channels(read_channels(path, topics))
