"""Inline SVG sparklines: one polyline of a signal, no axes."""

from __future__ import annotations

import html

import numpy as np

POINTS = 120
"""At most this many points per line (a 90 s episode has 2,700 samples)."""


def sparkline(
    values: np.ndarray, label: str, width: int = 180, height: int = 34, color: str = "#2563eb"
) -> str:
    """An ``<svg>`` of ``values`` (N,) scaled to its own range, with its range in the title."""
    v = np.asarray(values, dtype=float)
    if len(v) > POINTS:
        v = v[np.linspace(0, len(v) - 1, POINTS).astype(int)]
    if len(v) == 0:
        v = np.zeros(2)
    lo, hi = float(v.min()), float(v.max())
    span = hi - lo if hi > lo else 1.0
    x = np.linspace(1, width - 1, len(v))
    y = height - 2 - (v - lo) / span * (height - 4)
    points = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(x, y, strict=True))
    title = html.escape(f"{label}: {lo:.3g} to {hi:.3g}")
    return (
        f'<svg class="spark" width="{width}" height="{height}" viewBox="0 0 {width} {height}" '
        f'role="img" aria-label="{title}"><title>{title}</title>'
        f'<polyline fill="none" stroke="{color}" stroke-width="1.5" points="{points}"/></svg>'
    )
