"""Recoveries of a disturbed episode: the disturbance's peaks and the time from each back
within tolerance.

Back within tolerance: the injected offset at the follower's command is below TOLERANCE again.
The operator's intent beyond its own command is not recorded, and in contact the executed tool
point sits centimetres off the command by the press itself, so this times how long each push
lasted from its peak; it does not judge the operator's correction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dataset.quality.signals import EpisodeSignals

TOLERANCE = 0.002
"""m, an injected offset this small counts as back on the command."""


@dataclass(frozen=True)
class RecoveryMetrics:
    peaks: int | None
    """Local maxima of the disturbance's size above TOLERANCE; None when undisturbed."""
    recovery_max: float | None
    """s, the longest time from a peak back within TOLERANCE (to the end if never)."""
    recovery_mean: float | None


def peak_indices(size: np.ndarray, floor: float) -> list[int]:
    """Samples where a stretch of ``size`` > ``floor`` reaches its largest value."""
    above = np.concatenate([[False], size > floor, [False]])
    edges = np.flatnonzero(np.diff(above.astype(int)))
    return [int(s + np.argmax(size[s:e])) for s, e in zip(edges[::2], edges[1::2], strict=True)]


def recovery_metrics(signals: EpisodeSignals) -> RecoveryMetrics:
    if signals.disturbance is None:
        return RecoveryMetrics(None, None, None)
    size = np.linalg.norm(signals.disturbance, axis=1)
    back_on = size <= TOLERANCE
    times = []
    for k in peak_indices(size, TOLERANCE):
        back = np.flatnonzero(back_on[k:])
        end = k + int(back[0]) if len(back) else len(size) - 1
        times.append(float(signals.time[end] - signals.time[k]))
    if not times:
        return RecoveryMetrics(0, None, None)
    return RecoveryMetrics(len(times), max(times), float(np.mean(times)))
