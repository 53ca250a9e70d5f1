"""Outlier flags per metric by the IQR rule, each explained in words."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from core.errors import ConfigError
from dataset.quality.metrics import METRICS, EpisodeMetrics, MetricSpec

DEFAULT_IQR = 1.5
"""Tukey's multiplier: a value beyond Q1 - k IQR or Q3 + k IQR is an outlier."""
MIN_EPISODES = 4
"""Fewer episodes with a value than this: no quartiles, so no flags for that metric."""


class Side(StrEnum):
    HIGH = "high"
    LOW = "low"


@dataclass(frozen=True)
class Flag:
    metric: str
    side: Side
    value: float
    median: float
    fence: float
    """The crossed fence (Q3 + k IQR or Q1 - k IQR), in the metric's unit."""
    text: str
    """In words: ``duration 31.0 s: longest 5% (median 12.0 s, fence 20.1 s)``."""


def require_iqr(k: float) -> float:
    if not math.isfinite(k) or k <= 0:
        raise ConfigError(f"--iqr must be a positive number, got {k}")
    return k


def _fmt(value: float, unit: str) -> str:
    text = f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return f"{text} {unit}".rstrip()


def _flag(spec: MetricSpec, side: Side, value: float, values: np.ndarray, fence: float) -> Flag:
    beyond = np.count_nonzero(values >= value if side is Side.HIGH else values <= value)
    share = max(1, math.ceil(100 * beyond / len(values)))
    word = spec.high if side is Side.HIGH else spec.low
    median = float(np.median(values))
    text = (
        f"{spec.name} {_fmt(value, spec.unit)}: {word} {share}% "
        f"(median {_fmt(median, spec.unit)}, fence {_fmt(fence, spec.unit)})"
    )
    return Flag(spec.name, side, value, median, fence, text)


def flag_outliers(rows: list[EpisodeMetrics], k: float = DEFAULT_IQR) -> list[tuple[Flag, ...]]:
    """Per episode (in ``rows`` order) its flags, over every metric of :data:`METRICS`."""
    require_iqr(k)
    out: list[list[Flag]] = [[] for _ in rows]
    for spec in METRICS:
        present = [
            (i, float(v)) for i, r in enumerate(rows) if (v := r.value(spec.name)) is not None
        ]
        if len(present) < MIN_EPISODES:
            continue
        values = np.array([v for _, v in present])
        q1, q3 = np.percentile(values, [25, 75])
        low, high = q1 - k * (q3 - q1), q3 + k * (q3 - q1)
        for i, v in present:
            if v > high:
                out[i].append(_flag(spec, Side.HIGH, v, values, float(high)))
            elif v < low:
                out[i].append(_flag(spec, Side.LOW, v, values, float(low)))
    return [tuple(f) for f in out]
