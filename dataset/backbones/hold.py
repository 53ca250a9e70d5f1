"""The simplest backbone: hold the current joints and gripper for the whole chunk."""

from __future__ import annotations

import numpy as np

from core.errors import require_positive
from core.memory import require_fits
from dataset.backbone import Backbone, Observation
from dataset.features import STATE


class HoldBackbone(Backbone):
    """Chunk = H copies of the observed state (7 arm joints and the gripper opening)."""

    def __init__(self, horizon: int = 50) -> None:
        require_positive("hold:H", horizon)
        # One chunk of H x 8 float64 values is built per prediction.
        require_fits(f"hold:{horizon}", horizon * 8 * np.dtype(float).itemsize)
        self.horizon = horizon

    @property
    def id(self) -> str:
        return f"hold:{self.horizon}"

    @property
    def input_keys(self) -> frozenset[str]:
        return frozenset({STATE})

    def predict_chunk(self, observation: Observation) -> np.ndarray:
        state = np.asarray(observation[STATE], dtype=float)
        return np.tile(state, (self.horizon, 1))
