"""Motion metrics of the command: jerk and hesitations (motionless stretches)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dataset.quality.signals import EpisodeSignals

STILL_SPEED = 0.002
"""m/s: the commanded tool point moving slower than this is still."""
HESITATION = 0.5
"""s, the shortest still stretch that counts as a hesitation."""


@dataclass(frozen=True)
class MotionMetrics:
    jerk: float
    """m/s^3, RMS of the third finite difference of the commanded tool point."""
    hesitations: int
    hesitation_time: float
    """s, their total."""


def still_stretches(speed: np.ndarray, dt: float) -> list[tuple[int, int]]:
    """[start, end) sample ranges where ``speed`` < STILL_SPEED for HESITATION s or more,
    leaving out a stretch that reaches the last sample (the rest after the task)."""
    still = np.concatenate([[False], speed < STILL_SPEED, [False]])
    edges = np.flatnonzero(np.diff(still.astype(int)))
    out = []
    for start, end in zip(edges[::2], edges[1::2], strict=True):
        if (end - start) * dt >= HESITATION and end < len(speed):
            out.append((int(start), int(end)))
    return out


def motion_metrics(signals: EpisodeSignals) -> MotionMetrics:
    dt = signals.dt
    p = signals.desired
    jerk = 0.0
    if len(p) >= 4:
        third = np.diff(p, n=3, axis=0) / dt**3
        jerk = float(np.sqrt(np.mean(np.sum(third**2, axis=1))))
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / dt if len(p) > 1 else np.zeros(0)
    stretches = still_stretches(speed, dt)
    return MotionMetrics(
        jerk=jerk,
        hesitations=len(stretches),
        hesitation_time=float(sum(end - start for start, end in stretches) * dt),
    )
