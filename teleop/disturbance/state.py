"""The disturbance at one instant, as recorded with each sample."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DisturbanceState:
    """What was added to the operator's command: the follower tracks ``q_des + joints``."""

    offset: np.ndarray
    """(3,) m, the tool-point offset in the base frame that the joint offset realises."""
    joints: np.ndarray
    """(7,) rad, added to the operator's desired arm joints."""
