"""How far the estimated contact force is from the simulator's truth, in contact.

Validation only. At every 1 kHz step in contact (the task's detector) it compares the
observer's wrench (measured joints and commanded torques only) with the simulator's summed
contact forces, raw and low-pass filtered at the observer's own bandwidth (its gain, 1/s).
The momentum observer is by construction a first-order filter of the true external torque, so
the filtered truth is what a correct estimator must match; the raw truth shows how much of the
difference is contact that changes faster than that (a sliding tool hopping on and off).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleop.config import TeleopConfig
from teleop.follower import Follower
from teleop.ground_truth import contact_wrench
from teleop.session import Episode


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


def estimation_error(task: str, seed: int, config: TeleopConfig | None = None) -> EstimationError:
    """Run one scripted teleoperation episode (no cameras) and compare estimate and truth."""
    cfg = config or TeleopConfig()
    alpha = cfg.observer.gain * cfg.timestep
    est, raw, low = [], [], []
    filtered = np.zeros(3)
    with Episode(task, seed, cfg, render=False) as episode:

        def compare(f: Follower) -> None:
            nonlocal filtered
            point = f.dynamics.tool_pose(f.data.qpos[:9].copy())[0]
            truth = contact_wrench(episode.model, f.data, episode.robot, point)[:3]
            filtered = filtered + alpha * (truth - filtered)
            if episode.progress.contact:
                est.append(f.wrench_ext[:3].copy())
                raw.append(truth)
                low.append(filtered.copy())

        for _ in episode.samples(on_step=compare):
            pass
    if not est:
        return EstimationError(task, seed, 0, 0.0, 0.0, 0.0, 0.0, 0.0)
    e, t, lp = np.asarray(est), np.asarray(raw), np.asarray(low)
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
