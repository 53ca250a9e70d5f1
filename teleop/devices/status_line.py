"""The terminal's one-line status while a person drives, and its force bar."""

from __future__ import annotations

import sys
from typing import IO, TYPE_CHECKING

import numpy as np

from teleop.devices.keymap import status_keys
from teleop.devices.sink import EpisodeSink

if TYPE_CHECKING:
    from teleop.devices.hand_drive import HandDriveSource
    from teleop.devices.replay import TimedInput
    from teleop.sample import Sample
    from teleop.session import Episode

BAR_WIDTH = 10
UPDATE_EVERY = 3
"""Samples between redraws (10 Hz: readable, and cheap on a slow terminal)."""


def force_bar(fraction: float, width: int = BAR_WIDTH) -> str:
    """``[#####     ]`` for a fraction 0..1 of full scale."""
    n = int(round(min(max(fraction, 0.0), 1.0) * width))
    return "[" + "#" * n + " " * (width - n) + "]"


class StatusLine(EpisodeSink):
    """Redraws one line in place (carriage return); prints a line per finished episode."""

    def __init__(self, out: IO[str] = sys.stdout, keys: str | None = None) -> None:
        self.out = out
        self.keys = status_keys() if keys is None else keys
        self.kept = self.strict = self.loose = 0
        self._source: HandDriveSource | None = None
        self._task = ""
        self._n = 0

    def begin(self, episode: Episode, source: HandDriveSource) -> None:
        self._source, self._task, self._n = source, episode.task.name, 0

    def line(self, sample: Sample) -> str:
        assert self._source is not None
        force = float(np.linalg.norm(sample.wrench_ext[:3]))
        reflected = self._source.reflected_force
        fraction = reflected / self._source.config.feedback_full_scale
        now_strict = "yes" if sample.progress.strict else "no"
        now_loose = "yes" if sample.progress.loose or sample.progress.strict else "no"
        dx, dy, dz = self._source.site - sample.pose_executed.position
        return (
            f"{self._task} | {sample.phase:<7} | site dx {dx:+.3f} dy {dy:+.3f} dz {dz:+.3f} m"
            f" | done {100 * sample.progress.phase_cue:3.0f}% | force {force:5.1f} N | reflected "
            f"{reflected:5.1f} N {force_bar(fraction)} | t {sample.time:5.1f} s | strict "
            f"{now_strict} ({self.strict}/{self.kept}) loose {now_loose} ({self.loose}/"
            f"{self.kept}) | {self.keys}"
        )

    def sample(self, sample: Sample, inputs: list[TimedInput]) -> None:
        self._n += 1
        if self._n % UPDATE_EVERY == 1:
            self.out.write("\r\x1b[2K" + self.line(sample))
            self.out.flush()

    def end(self, episode: Episode, keep: bool) -> None:
        result = episode.result
        assert result is not None
        if keep:
            self.kept += 1
            self.strict += result.success_strict
            self.loose += result.success_loose or result.success_strict
        self.out.write("\r\x1b[2K")
        self.out.flush()
