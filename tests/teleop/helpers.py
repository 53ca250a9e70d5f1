"""Test helpers: command sources and scenes for tests (fakes live here, not in the library)."""

from __future__ import annotations

import numpy as np

from teleop.command_source import CommandSource, FollowerReadout, JointCommand
from teleop.config import HOME_Q, TeleopConfig
from teleop.operator.intervention import TriggerStyle
from teleop.robot.follower import Follower
from teleop.robot.panda_model import ToolSpec
from teleop.scene import scene_spec


class HoldSource(CommandSource):
    """Holds the home posture and finishes after ``duration`` seconds: it never touches anything."""

    def __init__(self, duration: float) -> None:
        self.duration = duration
        self._time = 0.0

    def reset(self, follower: FollowerReadout) -> None:
        self._time = 0.0

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        self._time = follower.time
        return JointCommand(np.asarray(HOME_Q), 0.0)

    @property
    def finished(self) -> bool:
        return self._time >= self.duration


def follower_in_empty_scene(seed: int = 0, config: TeleopConfig | None = None) -> Follower:
    """A follower at home above the bare table."""
    tool = ToolSpec()
    model = scene_spec(tool).compile()
    follower = Follower(model, tool, config or TeleopConfig(), seed)
    follower.reset(np.asarray(HOME_Q), 0.0)
    return follower


def run(follower: Follower, seconds: float) -> None:
    for _ in range(int(round(seconds / follower.dt))):
        follower.step()


def tool_site(follower: Follower) -> int:
    return follower.model.site("tool").id


def apply_at_tool(follower: Follower, force: np.ndarray) -> None:
    """Apply a world-frame force (3,) N at the tool point through ``xfrc_applied``."""
    m, d = follower.model, follower.data
    body = m.site_bodyid[tool_site(follower)]
    torque = np.cross(d.site_xpos[tool_site(follower)] - d.xipos[body], force)
    d.xfrc_applied[body] = np.concatenate([force, torque])


def predicted_offset(follower: Follower, force: np.ndarray) -> np.ndarray:
    """Tool displacement (3,) m that the joint stiffness predicts under a tool force (3,) N."""
    jac = follower.dynamics.tool_jacobian(follower.data.qpos[:9].copy())[:3, :7]
    stiffness = np.asarray(follower.config.impedance.stiffness)
    return jac @ ((jac.T @ force) / stiffness)


def ik_step(follower: Follower, q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Damped least-squares steps of arm joints ``q`` (7,) towards the tool position ``goal``
    (3,) m, keeping the orientation."""
    q = q.copy()
    _, rot0 = follower.tool_pose(np.asarray(HOME_Q))
    for _ in range(3):
        full = np.concatenate([q, follower.q[7:]])
        pos, rot = follower.dynamics.tool_pose(full)
        r = rot0 @ rot.T
        err = np.concatenate(
            [goal - pos, 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])]
        )
        jac = follower.dynamics.tool_jacobian(full)[:, :7]
        q += jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(6), err)
    return q


class SwaySource(CommandSource):
    """A stand-in policy: sways the first two joints about home, gripper fixed."""

    def reset(self, follower: FollowerReadout) -> None:
        pass

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        q = np.asarray(HOME_Q, dtype=float).copy()
        q[0] += 0.1 * np.sin(2.0 * follower.time)
        q[1] += 0.05 * np.sin(3.0 * follower.time)
        return JointCommand(q, 0.02)


QUICK_STYLE = TriggerStyle(
    stall_time=1.5,
    press_time=2.0,
    idle_time=0.3,
    off_target=0.02,
    near_height=0.03,
    max_duration=30.0,
    handback_time=0.3,
    cooldown=1.0,
)
"""An impatient operator: steps in after 0.3 s without contact or progress."""


class ShortPressSource(CommandSource):
    """A stand-in policy that arrives off the aim and presses short: over 2 s to ``lateral``
    (3,) m beside ``above`` (3,), then over 2 s down to ``depth`` m above ``contact_height``,
    and holds there until ``duration`` s. Joint commands by IK on the follower passed in."""

    def __init__(
        self,
        above: np.ndarray,
        contact_height: float,
        lateral: np.ndarray,
        depth: float,
        duration: float,
    ) -> None:
        self.above, self.lateral = np.asarray(above, float), np.asarray(lateral, float)
        self.contact_height, self.depth, self.duration = contact_height, depth, duration
        self._q = np.asarray(HOME_Q, dtype=float)
        self._start = np.zeros(3)
        self._time = 0.0

    def reset(self, follower: FollowerReadout) -> None:
        self._q = np.asarray(follower.q[:7], dtype=float).copy()
        self._start = follower.tool_pose(self._q)[0]
        self._time = 0.0

    def goal(self, t: float) -> np.ndarray:
        """The commanded tool point (3,), m, at ``t`` s."""
        beside = self.above + self.lateral
        if t < 2.0:
            return self._start + min(t / 2.0, 1.0) * (beside - self._start)
        low = np.r_[beside[:2], self.contact_height + self.depth]
        return beside + min((t - 2.0) / 2.0, 1.0) * (low - beside)

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        self._time = follower.time
        self._q = ik_step(follower, self._q, self.goal(follower.time))  # type: ignore[arg-type]
        return JointCommand(self._q.copy(), 0.0)

    @property
    def finished(self) -> bool:
        return self._time >= self.duration
