"""External torque and wrench estimation, as a real Franka does it.

A generalised-momentum observer (De Luca et al.) whose only inputs are the measured joints,
the commanded torques and the pinocchio model; it never reads the simulator's contacts.

Sign convention (Franka's ``tau_ext_hat_filtered`` / ``O_F_ext_hat_K``): the estimates are what
the robot exerts on its environment, the opposite of what the environment exerts on the robot.
Pressing down on a table gives a negative z force in the base frame.
"""

from __future__ import annotations

import numpy as np

from teleop.config import ObserverConfig


class MomentumObserver:
    """r = K_o (p - p0 - integral(tau + C^T qd - g - D qd + r) dt) estimates tau_env, (9,)."""

    def __init__(self, config: ObserverConfig, joint_damping: np.ndarray, dt: float) -> None:
        self.gain = config.gain
        self.joint_damping = np.asarray(joint_damping, dtype=float)
        self.dt = dt
        n = len(self.joint_damping)
        self._p0 = np.zeros(n)
        self._integral = np.zeros(n)
        self.residual = np.zeros(n)
        """Estimated torque of the environment on the robot, Nm (9,)."""

    def reset(self, mass: np.ndarray, qd: np.ndarray) -> None:
        """Start at rest: p0 = M qd, residual 0."""
        self._p0 = mass @ qd
        self._integral[:] = 0.0
        self.residual[:] = 0.0

    def update(
        self,
        mass: np.ndarray,
        coriolis: np.ndarray,
        gravity: np.ndarray,
        qd: np.ndarray,
        tau: np.ndarray,
    ) -> np.ndarray:
        """One step with M (9, 9), C (9, 9), g (9,), measured qd (9,) and commanded tau (9,)."""
        known = tau + coriolis.T @ qd - gravity - self.joint_damping * qd + self.residual
        self._integral += known * self.dt
        self.residual = self.gain * (mass @ qd - self._p0 - self._integral)
        return self.residual

    @property
    def tau_ext(self) -> np.ndarray:
        """Franka-sign external joint torques of the arm, Nm (7,)."""
        return -self.residual[:7]


def wrench_map(jacobian: np.ndarray, reg: float) -> np.ndarray:
    """The (6, 7) map W with w = W tau solving J^T w = tau in least squares.

    W = (J J^T + reg I)^-1 J for the tool-point Jacobian ``jacobian`` (6, 7), base frame; the
    wrench is [fx fy fz tx ty tz] in N and Nm at the tool point, base axes.
    """
    jjt = jacobian @ jacobian.T
    jjt[np.diag_indices(6)] += reg
    return np.linalg.solve(jjt, jacobian)


def wrench_from_torques(jacobian: np.ndarray, tau: np.ndarray, reg: float) -> np.ndarray:
    """Least-squares wrench (6,) with J^T w = tau, see :func:`wrench_map`."""
    return wrench_map(jacobian, reg) @ tau
