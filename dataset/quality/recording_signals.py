"""An episode's signals from its recording, through :mod:`recorder.reader` without images."""

from __future__ import annotations

from pathlib import Path

from dataset.operator_column import operator_label
from dataset.quality.signals import EpisodeSignals, SourceKind
from recorder.reader import read_episode
from recorder.recorded_episode import RecordedEpisode

REFLEX_EVENT = "safety_reflex"
"""The event kind the recorder writes when the safety reflex trips."""


def from_episode(ep: RecordedEpisode) -> EpisodeSignals:
    """The signals of a read episode (images are not looked at)."""
    header, outcome = ep.header, ep.outcome
    span = float(ep.time[-1] - ep.time[0]) + (1.0 / 30.0) if len(ep) else 0.0
    return EpisodeSignals(
        episode_id=ep.episode_id,
        source=SourceKind.RECORDING,
        file=str(ep.path),
        index=None,
        task=header.task if header is not None else None,
        time=ep.time,
        wrench=ep.wrench_ext,
        desired=ep.pose_desired[:, :3],
        executed=ep.pose_executed[:, :3],
        operator=operator_label(header),
        strict=outcome.success_strict if outcome else bool(ep.strict.any()),
        loose=outcome.success_loose if outcome else bool(ep.loose.any()),
        complete=ep.complete,
        duration=outcome.duration if outcome else span,
        disturbance_spec=header.disturbance if header is not None else None,
        disturbance=ep.disturbance,
        cue=ep.cue,
        reflex_events=sum(e.kind == REFLEX_EVENT for e in ep.events),
        hidden=dict(header.hidden) if header is not None else None,
        visible=dict(header.visible) if header is not None else None,
    )


def from_recording(path: str | Path) -> EpisodeSignals:
    """Read one ``.mcap`` (or ``.mcap.partial``); InputFileError names a damaged file."""
    return from_episode(read_episode(path, images=False))
