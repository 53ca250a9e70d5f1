"""Follower joint impedance with Franka's torque and torque-rate limits."""

from __future__ import annotations

import numpy as np

from teleop.config import ImpedanceConfig


class JointImpedance:
    """tau = K (q_d - q) - D qdot + C qdot + g, then rate-limited and saturated.

    A simulated arm has no gravity compensation of its own (the real Franka adds it on its side),
    so the model compensation is part of the command here.
    """

    def __init__(self, config: ImpedanceConfig, home_mass_diag: np.ndarray, dt: float) -> None:
        self.stiffness = np.asarray(config.stiffness, dtype=float)
        self.damping = 2.0 * config.damping_ratio * np.sqrt(self.stiffness * home_mass_diag)
        """D diagonal, Nm s/rad, from the mass matrix diagonal at home."""
        self.limit = np.asarray(config.torque_limit, dtype=float)
        self.max_delta = config.torque_rate_limit * dt
        self._previous = np.zeros(len(self.stiffness))

    def reset(self, tau: np.ndarray) -> None:
        """Restart the rate limiter from ``tau`` (7,), Nm."""
        self._previous = np.clip(np.asarray(tau, dtype=float), -self.limit, self.limit)

    def torque(
        self, q_des: np.ndarray, q: np.ndarray, qd: np.ndarray, nle: np.ndarray
    ) -> np.ndarray:
        """Commanded arm torque (7,) Nm from desired, measured joints (7,) and C qd + g (7,)."""
        raw = self.stiffness * (q_des - q) - self.damping * qd + nle
        prev = self._previous
        tau = np.minimum(np.maximum(raw, prev - self.max_delta), prev + self.max_delta)
        tau = np.minimum(np.maximum(tau, -self.limit), self.limit)
        self._previous = tau
        return tau
