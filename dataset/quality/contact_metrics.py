"""Contact metrics of one episode: first contact, time in contact, peak force against the
task's required force, time held at the completion, force chatter."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dataset.quality.signals import EpisodeSignals

CHATTER_WINDOW = 0.2
"""s, the moving mean subtracted from the force before its RMS (a high-pass at about 5 Hz)."""
MIN_CONTACT_SAMPLES = 10
"""Fewer samples in contact than this: no chatter figure."""


@dataclass(frozen=True)
class ContactMetrics:
    first_contact: float | None
    """s; None if the tool never touched."""
    contact_time: float
    """s."""
    peak_force: float
    """N, the largest pushing force, 0 if it never pushed."""
    overshoot: float | None
    """N above the required force (0 when the peak stays below); None without one."""
    hold_time: float | None
    """s with the visible completion at or above the task's done level; None without a cue."""
    chatter: float | None
    """N."""


def moving_mean(x: np.ndarray, width: int) -> np.ndarray:
    """(N,) centred moving mean over ``width`` samples, the ends padded with the edge values."""
    if width <= 1 or len(x) == 0:
        return x.astype(float)
    pad = width // 2
    padded = np.pad(x.astype(float), (pad, width - 1 - pad), mode="edge")
    return np.convolve(padded, np.ones(width) / width, mode="valid")


def chatter(push: np.ndarray, contact: np.ndarray, dt: float) -> float | None:
    """RMS (N) of the high-passed pushing force over the contact samples."""
    if int(contact.sum()) < MIN_CONTACT_SAMPLES:
        return None
    width = max(3, int(round(CHATTER_WINDOW / dt)) | 1)
    high = push - moving_mean(push, width)
    return float(np.sqrt(np.mean(high[contact] ** 2)))


def contact_metrics(
    signals: EpisodeSignals, required_force: float | None, done_cue: float | None
) -> ContactMetrics:
    contact, dt, push = signals.contact, signals.dt, signals.push
    touched = np.flatnonzero(contact)
    peak = float(max(0.0, push.max(initial=0.0)))
    hold = None
    if signals.cue is not None and done_cue is not None:
        hold = float(np.count_nonzero(signals.cue >= done_cue) * dt)
    return ContactMetrics(
        first_contact=float(signals.time[touched[0]]) if len(touched) else None,
        contact_time=float(len(touched) * dt),
        peak_force=peak,
        overshoot=max(0.0, peak - required_force) if required_force is not None else None,
        hold_time=hold,
        chatter=chatter(push, contact, dt),
    )
