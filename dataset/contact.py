"""Contact from the estimated force only: a threshold with hysteresis."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactDetector:
    """In contact from the first sample with |f| > ``on`` until the first with |f| < ``off``."""

    on: float = 3.0
    """N, estimated tool force norm that starts contact."""
    off: float = 1.5
    """N, force norm below which contact ends."""

    def __call__(self, wrench: np.ndarray) -> np.ndarray:
        """(N,) bool from estimated wrenches (N, 6)."""
        force = np.linalg.norm(wrench[:, :3], axis=1)
        out = np.zeros(len(force), dtype=bool)
        state = False
        for i, f in enumerate(force):
            state = f > self.on if not state else f >= self.off
            out[i] = state
        return out
