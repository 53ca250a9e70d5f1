"""Build a Rerun recording of one or more episodes and save, serve or spawn it."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path

import rerun as rr

from core.errors import ConfigError, OutputExistsError
from core.partial import partial_path
from recorder.reader import read_episode
from recorder.recorded_episode import RecordedEpisode
from viewer.blueprint import contact_blueprint
from viewer.display import FLUSH_TIMEOUT_S, has_display
from viewer.rerun_log import log_episode

APPLICATION_ID = "vt_bridge_studio"


class ViewMode(StrEnum):
    SAVE = "save"
    SERVE = "serve"
    SPAWN = "spawn"


def default_mode() -> ViewMode:
    """Headless (save) without a display, else spawn the viewer."""
    return ViewMode.SPAWN if has_display() else ViewMode.SAVE


def load_episodes(paths: list[Path]) -> list[RecordedEpisode]:
    """Read every file; several episodes must share one task so their profiles compare."""
    episodes = [read_episode(p) for p in paths]
    tasks = sorted({e.header.task for e in episodes if e.header is not None})
    if len(tasks) > 1:
        raise ConfigError(f"overlaid episodes must share one task, got: {', '.join(tasks)}")
    return episodes


def save_view(episodes: list[RecordedEpisode], out: Path) -> Path:
    """Write an .rrd with the contact blueprint; the file appears only when complete."""
    if out.exists():
        raise OutputExistsError(out)
    tmp = partial_path(out)
    tmp.unlink(missing_ok=True)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=episodes[0].episode_id)
    roots = [e.episode_id for e in episodes]
    rec.save(tmp, default_blueprint=contact_blueprint([f"episodes/{r}" for r in roots]))
    for episode in episodes:
        log_episode(rec, episode)
    rec.flush()
    rec.disconnect()
    tmp.rename(out)
    return out


def live_view(episodes: list[RecordedEpisode], mode: ViewMode) -> rr.RecordingStream:
    """Stream to a spawned viewer or serve over gRPC (the caller keeps the process alive)."""
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=episodes[0].episode_id)
    blueprint = contact_blueprint([f"episodes/{e.episode_id}" for e in episodes])
    if mode is ViewMode.SPAWN:
        rec.spawn(default_blueprint=blueprint)
    else:
        rec.serve_grpc(default_blueprint=blueprint)
    for episode in episodes:
        log_episode(rec, episode)
    rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
    return rec
