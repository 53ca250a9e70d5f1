"""Typed value objects that leave the teleoperation layer: one 30 Hz sample, one episode result."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleop.command_source import LeaderState, SharedControlState
from teleop.disturbance.state import DisturbanceState
from teleop.robot.safety import ReflexEvent
from teleop.tasks.base import TaskProgress, TaskVariation


@dataclass(frozen=True)
class Pose:
    """A tool pose in the base frame."""

    position: np.ndarray
    """m (3,)."""
    quaternion: np.ndarray
    """(4,) x y z w, unit."""


@dataclass(frozen=True)
class Sample:
    """Everything recorded at one 30 Hz instant; all channels share ``time``."""

    time: float
    """s since the episode start (simulation time)."""
    q: np.ndarray
    """Measured joints, rad (9,): 7 arm, 2 fingers (m)."""
    qd: np.ndarray
    """Measured joint velocities (9,)."""
    tau: np.ndarray
    """Measured joint torques, Nm (9,) (fingers: N)."""
    q_des: np.ndarray
    """Desired arm joints, rad (7,): the command source's (the operator's, in teleoperation).
    The controller tracks them, plus ``disturbance.joints`` in a disturbed demonstration."""
    gripper_command: float
    """Commanded opening per finger, m."""
    pose_desired: Pose
    """Tool pose from the desired joints."""
    pose_executed: Pose
    """Tool pose from the measured joints."""
    wrench_ext: np.ndarray
    """Estimated external wrench at the tool point, Franka sign, base frame, [N, Nm] (6,)."""
    tau_ext: np.ndarray
    """Estimated external arm torques, Franka sign, Nm (7,)."""
    contact_wrench: np.ndarray
    """Simulator ground truth, same frame and sign as ``wrench_ext`` (6,): validation only."""
    leader: LeaderState | None
    """The leader's state (None when a policy drives the follower)."""
    progress: TaskProgress
    phase: str
    """What the command source is doing (operator phase)."""
    images: dict[str, np.ndarray] | None
    """RGB (H, W, 3) uint8 by camera name, or None without rendering."""
    shared: SharedControlState | None = None
    """Policy command and operator correction under shared control; None otherwise."""
    disturbance: DisturbanceState | None = None
    """What was injected between the command and the follower; None when not disturbed."""
    label: np.ndarray | None = None
    """(8,) the shadow operator's desired arm joints, rad, and gripper, m, while a policy
    drives (``q_des`` is then the policy's command); None otherwise."""


@dataclass(frozen=True)
class EpisodeResult:
    """How an episode ended."""

    task: str
    instruction: str
    seed: int
    variation: TaskVariation
    success_strict: bool
    success_loose: bool
    duration: float
    """s of simulated time."""
    peak_force: float
    """N, the largest estimated tool force norm among the samples."""
    reflex: ReflexEvent | None
    finished: bool
    """True when the command source finished before the time limit."""
