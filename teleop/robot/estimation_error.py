"""How far the estimated contact force is from the simulator's truth, in contact.

Validation only. At every 1 kHz step in contact (the task's detector) it compares the
observer's wrench (measured joints and commanded torques only) with the simulator's summed
contact forces, raw and low-pass filtered at the observer's own bandwidth (its gain, 1/s).
The momentum observer is by construction a first-order filter of the true external torque, so
the filtered truth is what a correct estimator must match; the raw truth shows how much of the
difference is contact that changes faster than that (a sliding tool hopping on and off).
One scripted episode's comparison is :func:`teleop.validation.estimation_error`.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from teleop.config import TeleopConfig
from teleop.robot.follower import Follower
from teleop.robot.geoms import RobotGeoms
from teleop.robot.ground_truth import contact_wrench


@dataclass(frozen=True)
class EstimationError:
    task: str
    seed: int
    steps: int
    """1 kHz steps in contact."""
    rms_force: float
    """N, RMS of the norm of (estimated - filtered true) force, in contact."""
    rms_force_raw: float
    """N, the same against the unfiltered truth."""
    mean_z_estimated: float
    """N, mean estimated z force in contact (Franka sign: pressing down is negative)."""
    mean_z_true: float
    """N, mean true z force in contact (unfiltered)."""
    contact_fraction: float
    """Fraction of the steps in contact in which the robot really touched (the truth is
    nonzero): below 1 when the tool hops."""

    @property
    def z_bias(self) -> float:
        """(mean estimated - mean true) / |mean true| in z; 0 without force."""
        if abs(self.mean_z_true) < 1e-9:
            return 0.0
        return (self.mean_z_estimated - self.mean_z_true) / abs(self.mean_z_true)


class ForceComparison:
    """Estimate and truth at every step, kept for the steps in contact."""

    def __init__(self, config: TeleopConfig, model: mujoco.MjModel, robot: RobotGeoms) -> None:
        self.alpha = config.observer.gain * config.timestep
        self.model = model
        self.robot = robot
        self.est: list[np.ndarray] = []
        self.raw: list[np.ndarray] = []
        self.low: list[np.ndarray] = []
        self.filtered = np.zeros(3)

    def step(self, f: Follower, in_contact: bool) -> None:
        point = f.dynamics.tool_pose(f.data.qpos[:9].copy())[0]
        truth = contact_wrench(self.model, f.data, self.robot, point)[:3]
        self.filtered = self.filtered + self.alpha * (truth - self.filtered)
        if in_contact:
            self.est.append(f.wrench_ext[:3].copy())
            self.raw.append(truth)
            self.low.append(self.filtered.copy())

    def result(self, task: str, seed: int) -> EstimationError:
        if not self.est:
            return EstimationError(task, seed, 0, 0.0, 0.0, 0.0, 0.0, 0.0)
        e, t, lp = np.asarray(self.est), np.asarray(self.raw), np.asarray(self.low)
        return EstimationError(
            task,
            seed,
            len(e),
            float(np.sqrt(np.mean(np.sum((e - lp) ** 2, axis=1)))),
            float(np.sqrt(np.mean(np.sum((e - t) ** 2, axis=1)))),
            float(e[:, 2].mean()),
            float(t[:, 2].mean()),
            float(np.mean(np.linalg.norm(t, axis=1) > 1e-6)),
        )
