"""External torque and wrench estimation, as a real Franka does it.

A generalised-momentum observer (De Luca et al.) whose only inputs are the measured joints,
the commanded torques and the pinocchio model; it never reads the simulator's contacts.

Sign convention (Franka's ``tau_ext_hat_filtered`` / ``O_F_ext_hat_K``): the estimates are what
the robot exerts on its environment, the opposite of what the environment exerts on the robot.
Pressing down on a table gives a negative z force in the base frame.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from teleop.config import ObserverConfig
from teleop.robot.small_linalg import damped_wrench_map


@njit(cache=True)
def momentum_update(
    gain: float,
    joint_damping: np.ndarray,
    dt: float,
    p0: np.ndarray,
    integral: np.ndarray,
    residual: np.ndarray,
    momentum: np.ndarray,
    coriolis_t_qd: np.ndarray,
    gravity: np.ndarray,
    qd: np.ndarray,
    tau: np.ndarray,
) -> None:
    """One observer step in place on ``integral`` and ``residual`` (n,), from the momentum
    M qd (n,), C^T qd (n,) and g (n,) at the measured joints. Compiled: the follower calls it
    at 1 kHz."""
    for i in range(qd.shape[0]):
        known = tau[i] + coriolis_t_qd[i] - gravity[i] - joint_damping[i] * qd[i] + residual[i]
        integral[i] += known * dt
    for i in range(qd.shape[0]):
        residual[i] = gain * (momentum[i] - p0[i] - integral[i])


class MomentumObserver:
    """r = K_o (p - p0 - integral(tau + C^T qd - g - D qd + r) dt) estimates tau_env, (9,)."""

    def __init__(self, config: ObserverConfig, joint_damping: np.ndarray, dt: float) -> None:
        self.gain = config.gain
        self.joint_damping = np.asarray(joint_damping, dtype=float)
        self.dt = dt
        n = len(self.joint_damping)
        self.p0 = np.zeros(n)
        """Generalised momentum at the start, (9,)."""
        self.integral = np.zeros(n)
        """Integral of the known torques and the residual, (9,), updated in place."""
        self.residual = np.zeros(n)
        """Estimated torque of the environment on the robot, Nm (9,), updated in place."""

    def reset(self, mass: np.ndarray, qd: np.ndarray) -> None:
        """Start at rest: p0 = M qd, residual 0."""
        self.p0 = mass @ qd
        self.integral[:] = 0.0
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
        qd = np.asarray(qd, dtype=float)
        momentum_update(
            self.gain,
            self.joint_damping,
            self.dt,
            self.p0,
            self.integral,
            self.residual,
            np.asarray(mass, dtype=float) @ qd,
            np.asarray(coriolis, dtype=float).T @ qd,
            np.asarray(gravity, dtype=float),
            qd,
            np.asarray(tau, dtype=float),
        )
        return self.residual

    @property
    def tau_ext(self) -> np.ndarray:
        """Franka-sign external joint torques of the arm, Nm (7,)."""
        return -self.residual[:7]


def wrench_map(jacobian: np.ndarray, reg: float) -> np.ndarray:
    """The (6, 7) map W with w = W tau solving J^T w = tau in least squares.

    W = (J J^T + reg I)^-1 J for the tool-point Jacobian ``jacobian`` (6, 7), base frame; the
    wrench is [fx fy fz tx ty tz] in N and Nm at the tool point, base axes. A Cholesky solve
    (:func:`~teleop.robot.small_linalg.damped_wrench_map`): the matrix is symmetric positive
    definite.
    """
    return damped_wrench_map(np.asarray(jacobian, dtype=float), reg)


def wrench_from_torques(jacobian: np.ndarray, tau: np.ndarray, reg: float) -> np.ndarray:
    """Least-squares wrench (6,) with J^T w = tau, see :func:`wrench_map`."""
    return wrench_map(jacobian, reg) @ tau
