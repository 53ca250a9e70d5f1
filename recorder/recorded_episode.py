"""A recorded episode as aligned arrays on its 30 Hz grid: what dataset, adapter and viewer use."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from recorder.metadata import EpisodeHeader, EpisodeOutcome


@dataclass(frozen=True)
class RecordedEvent:
    time: float
    """s since the episode start."""
    kind: str
    reason: str


@dataclass(frozen=True)
class RecordedEpisode:
    """N samples; every array's first axis is the sample index. Frames and signs as recorded:
    base frame ``panda_link0``, Franka sign for the estimated and true wrenches."""

    path: Path
    complete: bool
    """The file finished normally (final metadata and footer); False for damaged files."""
    header: EpisodeHeader | None
    """None only if even the start metadata was lost."""
    outcome: EpisodeOutcome | None
    """None for an incomplete episode."""
    time: np.ndarray
    """s (N,) of simulation time from the episode start (log time - ``header.start_time_ns``)."""
    q: np.ndarray
    """Measured joints (N, 9): 7 arm rad, 2 fingers m."""
    qd: np.ndarray
    """(N, 9)."""
    tau: np.ndarray
    """Measured joint torques (N, 9), Nm."""
    q_des: np.ndarray
    """Desired arm joints (N, 7), rad."""
    gripper_command: np.ndarray
    """(N,) m per finger."""
    pose_desired: np.ndarray
    """(N, 7): x y z in m, then qx qy qz qw."""
    pose_executed: np.ndarray
    """(N, 7)."""
    wrench_ext: np.ndarray
    """(N, 6) N and Nm at the tool point."""
    tau_ext: np.ndarray
    """(N, 7) Nm."""
    contact_wrench: np.ndarray
    """(N, 6) simulator ground truth, validation only."""
    phase: list[str]
    contact: np.ndarray
    """(N,) bool."""
    loose: np.ndarray
    strict: np.ndarray
    cue: np.ndarray
    """(N,) visible completion 0..1."""
    leader_q: np.ndarray | None = None
    """(N, 7) rad, teleoperation only."""
    leader_qd: np.ndarray | None = None
    feedback_torque: np.ndarray | None = None
    """(N, 7) Nm."""
    hand_wrench: np.ndarray | None = None
    """(N, 6)."""
    policy_command: np.ndarray | None = None
    """(N, 8) the policy's own command (7 arm joints rad, gripper m), shared control only;
    ``q_des``/``gripper_command`` hold what the follower tracked (policy + correction)."""
    correction: np.ndarray | None = None
    """(N, 8) the operator's delta through the leader (zero while passive)."""
    intervening: np.ndarray | None = None
    """(N,) bool, the operator was correcting."""
    disturbance: np.ndarray | None = None
    """(N, 3) m, the tool offset injected in a disturbed demonstration (base frame); the
    follower tracked ``q_des + disturbance_joints``. None when not disturbed."""
    disturbance_joints: np.ndarray | None = None
    """(N, 7) rad, the joint offset the follower added to ``q_des``."""
    label: np.ndarray | None = None
    """(N, 8) the shadow operator's desired command (7 arm joints rad, gripper m) while a
    policy drove (``q_des`` holds the policy's); None otherwise."""
    images: dict[str, list[bytes]] = field(default_factory=dict)
    """JPEG bytes per camera (``left``, ``wrist``), one per sample."""
    events: list[RecordedEvent] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.time)

    @property
    def episode_id(self) -> str:
        return self.header.episode_id if self.header is not None else self.path.stem
