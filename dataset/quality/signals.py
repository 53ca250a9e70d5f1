"""What the metrics read from one episode, the same whether it comes from a recording or an
export: the estimated force, the desired and executed tool points, and the outcome."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from functools import cached_property

import numpy as np

from dataset.contact import ContactDetector


class SourceKind(StrEnum):
    RECORDING = "recording"
    EXPORT = "export"


CONTACT = ContactDetector()
"""Contact from the estimated force (3 N on, 1.5 N off), on recordings and exports alike, so
one episode's metrics agree whichever way it was read."""


@dataclass(frozen=True)
class EpisodeSignals:
    """N samples on the 30 Hz grid; arrays share the first axis. None: not in the source."""

    episode_id: str
    source: SourceKind
    file: str
    """The recording, or the export root."""
    index: int | None
    """The episode index in an export; None for a recording."""
    task: str | None
    """Registered task name; None when the source does not say (an export)."""
    time: np.ndarray
    """(N,) s from the episode start."""
    wrench: np.ndarray
    """(N, 6) estimated wrench at the tool point, N and Nm, Franka sign (pushing down: fz < 0)."""
    desired: np.ndarray
    """(N, 3) m, the commanded tool point (base frame)."""
    executed: np.ndarray
    """(N, 3) m, the executed tool point."""
    operator: str
    """``script``, ``person:DEVICE`` or ``policy:NAME`` (the export's ``operator`` column)."""
    strict: bool | None
    loose: bool | None
    complete: bool | None
    duration: float
    """s, the recorded outcome's duration, else the span of the samples."""
    disturbance_spec: str | None
    """The ``--disturb`` SPEC, "" when undisturbed; None when the source does not say."""
    disturbance: np.ndarray | None = None
    """(N, 3) m, the injected tool offset; None when not disturbed."""
    cue: np.ndarray | None = None
    """(N,) the task's visible completion 0..1; recordings only."""
    reflex_events: int | None = None
    """Safety-reflex events; recordings only."""
    hidden: dict[str, float] | None = None
    """Hidden contact parameters, analysis only; recordings only."""
    visible: dict[str, float] | None = None

    def __len__(self) -> int:
        return len(self.time)

    @property
    def push(self) -> np.ndarray:
        """(N,) N, the estimated force pushing down on the object (-fz)."""
        return -self.wrench[:, 2]

    @property
    def z_offset(self) -> np.ndarray:
        """(N,) m, desired minus executed tool height."""
        return self.desired[:, 2] - self.executed[:, 2]

    @cached_property
    def contact(self) -> np.ndarray:
        """(N,) bool from the estimated force (:data:`CONTACT`)."""
        return CONTACT(self.wrench)

    @property
    def dt(self) -> float:
        """s, the mean sample period (recorded stamps are rounded to the millisecond)."""
        if len(self.time) < 2:
            return 1.0 / 30.0
        return float(self.time[-1] - self.time[0]) / (len(self.time) - 1)
