"""What an episode recorded, as one digest that its wall-clock stamp does not change.

Two recordings of one seed differ in their bytes only by ``start_time_ns`` (``recorder.clock``),
so comparing files says nothing. The digest covers every aligned array, the camera images, the
events, the outcome and the header without its start stamp: the same for two recordings of the
same episode, different as soon as one sample of one channel differs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

from recorder.reader import read_episode
from recorder.recorded_episode import RecordedEpisode

STAMP_FIELDS = ("start_time_ns",)
"""Header fields left out: when the recording was made, not what it recorded."""


def content_digest(episode: RecordedEpisode | str | Path) -> str:
    """sha256 (hex) of the episode's content; a path is read with its images."""
    if not isinstance(episode, RecordedEpisode):
        episode = read_episode(episode)
    h = hashlib.sha256()
    for f in dataclasses.fields(episode):
        value = getattr(episode, f.name)
        if f.name == "path":
            continue
        h.update(f.name.encode())
        if isinstance(value, np.ndarray):
            h.update(f"{value.dtype.str}{value.shape}".encode())
            h.update(np.ascontiguousarray(value).tobytes())
        elif f.name == "images":
            for camera in sorted(value):
                h.update(camera.encode())
                for frame in value[camera]:
                    h.update(len(frame).to_bytes(8, "little"))
                    h.update(frame)
        else:
            h.update(json.dumps(_plain(value), sort_keys=True, default=str).encode())
    return h.hexdigest()


def _plain(value: object) -> object:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        data = dataclasses.asdict(value)
        for name in STAMP_FIELDS:
            data.pop(name, None)
        return data
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value
