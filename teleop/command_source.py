"""The small interface through which anything drives the follower: a leader arm or a policy."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol

import numpy as np


class FollowerReadout(Protocol):
    """What a command source may read of the follower: its measured signals only. The
    arrays are the follower's own buffers, overwritten by its next step: copy what you keep."""

    @property
    def time(self) -> float: ...

    q: np.ndarray
    """Measured joints, rad (9,)."""
    qd: np.ndarray
    """Measured joint velocities, rad/s (9,)."""
    wrench_ext: np.ndarray
    """Estimated external wrench, Franka sign, base frame (6,)."""

    @property
    def tau_ext(self) -> np.ndarray: ...
    def tool_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool position (3,) m and rotation (3, 3) for arm joints ``q`` (7,) (kinematics)."""
        ...


@dataclass(frozen=True)
class JointCommand:
    """Desired follower joints (7,) rad and the gripper opening per finger, m."""

    q_des: np.ndarray
    gripper: float


@dataclass(frozen=True)
class LeaderState:
    """The leader's side of a bilateral sample."""

    q: np.ndarray
    """rad (7,)."""
    qd: np.ndarray
    """rad/s (7,)."""
    feedback_torque: np.ndarray
    """Nm (7,), reflected contact torque on the leader."""
    hand_wrench: np.ndarray
    """N, Nm (6,), the operator's hand on the leader's tool, base frame."""


@dataclass(frozen=True)
class SharedControlState:
    """Shared control at one instant: what the policy commanded and what the operator added.

    The follower's desired command is ``policy_command + correction`` (arm joints and gripper).
    """

    policy_command: np.ndarray
    """(8,): the policy's own desired arm joints, rad (7), and gripper opening, m."""
    correction: np.ndarray
    """(8,): the operator's delta through the leader, same units; zero while passive."""
    intervening: bool
    """The operator is correcting (its hand pushes on the leader)."""


class CommandSource(ABC):
    """Called once per control step; it may hold its output between its own updates."""

    @abstractmethod
    def reset(self, follower: FollowerReadout) -> None:
        """Start an episode with the follower at rest."""

    @abstractmethod
    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        """The command for this step; ``visible_cue`` is the task's visible completion (0..1)."""

    @property
    def finished(self) -> bool:
        """True when the source has nothing more to do."""
        return False

    @property
    def phase(self) -> str:
        """A short name of what the source is doing now."""
        return ""

    def leader_state(self) -> LeaderState | None:
        """The leader's state where there is one (teleoperation)."""
        return None

    def shared_state(self) -> SharedControlState | None:
        """Policy command and operator correction where a policy and an operator share control."""
        return None

    def label(self) -> np.ndarray | None:
        """(8,) the operator's desired arm joints, rad, and gripper, m, where an operator
        labels a policy's rollout in shadow (:mod:`teleop.operator.shadow`)."""
        return None
