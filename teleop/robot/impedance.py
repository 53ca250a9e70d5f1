"""Follower joint impedance with Franka's torque and torque-rate limits."""

from __future__ import annotations

import numpy as np
from numba import njit

from teleop.config import ImpedanceConfig


@njit(cache=True)
def clamp(x: float, lo: float, hi: float) -> float:
    """``np.minimum(np.maximum(x, lo), hi)`` for one value (NaN propagates, as in NumPy)."""
    if x != x:
        return x
    return min(max(x, lo), hi)


@njit(cache=True)
def rate_limited_torque(
    stiffness: np.ndarray,
    damping: np.ndarray,
    limit: np.ndarray,
    max_delta: float,
    previous: np.ndarray,
    q_des: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    nle: np.ndarray,
    out: np.ndarray,
) -> None:
    """``out`` (n,) Nm = K (q_d - q) - D qd + nle, within ``previous`` +- ``max_delta`` and
    +- ``limit``; ``previous`` becomes ``out``. Compiled: the follower calls it at 1 kHz."""
    for i in range(out.shape[0]):
        raw = stiffness[i] * (q_des[i] - q[i]) - damping[i] * qd[i] + nle[i]
        tau = clamp(raw, previous[i] - max_delta, previous[i] + max_delta)
        tau = clamp(tau, -limit[i], limit[i])
        out[i] = tau
        previous[i] = tau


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
        self.previous = np.zeros(len(self.stiffness))
        """The last commanded torque, Nm (7,): the rate limiter's state, updated in place."""

    def reset(self, tau: np.ndarray) -> None:
        """Restart the rate limiter from ``tau`` (7,), Nm."""
        self.previous = np.clip(np.asarray(tau, dtype=float), -self.limit, self.limit)

    def torque(
        self, q_des: np.ndarray, q: np.ndarray, qd: np.ndarray, nle: np.ndarray
    ) -> np.ndarray:
        """Commanded arm torque (7,) Nm from desired, measured joints (7,) and C qd + g (7,)."""
        tau = np.empty(len(self.stiffness))
        rate_limited_torque(
            self.stiffness,
            self.damping,
            self.limit,
            self.max_delta,
            self.previous,
            np.asarray(q_des, dtype=float),
            np.asarray(q, dtype=float),
            np.asarray(qd, dtype=float),
            np.asarray(nle, dtype=float),
            tau,
        )
        return tau
