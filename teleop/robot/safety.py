"""A Franka-like safety reflex: past a bound on the estimated contact the arm stops and holds."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from teleop.config import SafetyConfig


@dataclass(frozen=True)
class ReflexEvent:
    """The moment the reflex fired; recorded, never dropped."""

    time: float
    """s since the episode start."""
    reason: str
    """Which bound was crossed, e.g. ``force 93.1 N > 90 N``."""


class SafetyReflex:
    """Checks the estimates each control step; after the first trip it stays tripped."""

    def __init__(self, config: SafetyConfig) -> None:
        self.config = config
        self._max_joint = np.asarray(config.max_joint_torque, dtype=float)
        self.event: ReflexEvent | None = None

    @property
    def tripped(self) -> bool:
        return self.event is not None

    def check(self, time: float, tau_ext: np.ndarray, wrench: np.ndarray) -> bool:
        """Return True when tripped (now or before). tau_ext (7,) Nm, wrench (6,) N / Nm."""
        if self.event is not None:
            return True
        force = math.sqrt(float(wrench[:3] @ wrench[:3]))
        torque = math.sqrt(float(wrench[3:] @ wrench[3:]))
        over = np.abs(tau_ext) > self._max_joint
        if force > self.config.max_force:
            reason = f"force {force:.1f} N > {self.config.max_force:g} N"
        elif torque > self.config.max_torque:
            reason = f"torque {torque:.1f} Nm > {self.config.max_torque:g} Nm"
        elif over.any():
            j = int(np.argmax(over))
            reason = f"joint {j + 1} torque {tau_ext[j]:.1f} Nm > {self._max_joint[j]:g} Nm"
        else:
            return False
        self.event = ReflexEvent(time, reason)
        return True
