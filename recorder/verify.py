"""Check recordings: one row per file, and whether any failed."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import InputFileError
from recorder.mcap_records import read_contents
from recorder.reader import read_episode
from recorder.ros2_types import SPEC_BY_TOPIC
from teleop.devices.replay import DEVICE_TOPIC


@dataclass(frozen=True)
class VerifyRow:
    path: Path
    ok: bool
    complete: bool
    duration: float
    """s covered by the valid samples."""
    samples: dict[str, int]
    """Messages per channel."""
    gaps: int
    """Steps longer than 1.5 sample periods on any channel."""
    nans: int
    """1 when the reader rejected the file for a NaN or infinite value, else 0."""
    problem: str

    def line(self) -> str:
        status = "ok  " if self.ok else "FAIL"
        state = "complete" if self.complete else "incomplete"
        per_sample = [
            n
            for t, n in self.samples.items()
            if t != DEVICE_TOPIC  # a person's input: at its own 100 Hz
            and (SPEC_BY_TOPIC.get(t, None) is None or SPEC_BY_TOPIC[t].per_sample)
        ]
        low, high = (min(per_sample), max(per_sample)) if per_sample else (0, 0)
        counts = f"{low}" if low == high else f"{low}-{high}"
        text = (
            f"{status} {self.path}: {state}, {self.duration:.2f} s, {counts} samples on each "
            f"of {len(per_sample)} channels, gaps {self.gaps}, NaNs {self.nans}"
        )
        return text + (f" - {self.problem}" if self.problem else "")


def verify_file(path: Path, *, allow_incomplete: bool = False) -> VerifyRow:
    """Read and validate one file; incomplete files fail unless ``allow_incomplete``."""
    counts: dict[str, int] = {}
    gaps = 0
    try:
        contents = read_contents(path)
        for ch in contents.channels.values():
            times = np.array(sorted(m.log_time for m in contents.messages if m.channel_id == ch.id))
            counts[ch.topic] = len(times)
            if ch.topic != "/follower/events" and len(times) > 1:
                gaps += int(np.sum(np.diff(times) / 1e9 > 1.5 / 30.0))
        episode = read_episode(path, images=False)
    except InputFileError as exc:
        nans = 1 if "NaN" in exc.problem else 0
        return VerifyRow(path, False, False, 0.0, counts, gaps, nans, exc.problem)
    problem = "" if episode.complete else "incomplete recording"
    ok = episode.complete or allow_incomplete
    duration = float(episode.time[-1] - episode.time[0]) if len(episode) > 1 else 0.0
    return VerifyRow(path, ok, episode.complete, duration, counts, gaps, 0, problem)
