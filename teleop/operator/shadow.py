"""Expert labels on the policy's own states: the operator rides the leader in shadow.

The policy drives the follower as in evaluation; the follower tracks the policy's command alone.
The scripted operator grips the leader from the start and works through its task as if it
were in control: its hand's spring-damper pushes on the leader, which is carried along by the
policy's change of command (as when the operator corrects under shared control) and reflects
the follower's contact torque. It feels and sees what it would in shared control, and never
takes over. The leader's joints are then what the operator would command from where the
policy has taken the robot: the label, recorded at every frame (DAgger with the scripted
operator as the labeller; the simulated counterpart of a person correcting).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleop.command_source import CommandSource, FollowerReadout, JointCommand, LeaderState
from teleop.config import TeleopConfig
from teleop.operator.felt_click import Role
from teleop.operator.policy_driven import PolicyDriven
from teleop.operator.scripted import ScriptedOperator
from teleop.robot.leader import Leader

if TYPE_CHECKING:  # the tasks hand the operator its plan; it needs no more of them
    from teleop.tasks.base import Task


class ShadowOperator(PolicyDriven):
    """``policy`` drives; :meth:`label` is the operator's desired command at each step."""

    def __init__(self, policy: CommandSource, leader: Leader, operator: ScriptedOperator) -> None:
        self.policy = policy
        self.leader = leader
        self.operator = operator
        self._prev_policy_q = np.zeros(7)
        self._label = np.zeros(8)

    def reset(self, follower: FollowerReadout) -> None:
        self.policy.reset(follower)
        q = np.asarray(follower.q[:7], dtype=float)
        self.leader.reset(q)
        self.operator.reset(self.leader)
        self._prev_policy_q = q.copy()
        self._label = np.r_[q, self.operator.plan.gripper]

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        t = follower.time
        command = self.policy.step(follower, visible_cue)
        policy_q = np.asarray(command.q_des, dtype=float)
        self.leader.ride(policy_q - self._prev_policy_q)
        if self.operator.due(t):
            seen = follower.tool_pose(np.asarray(follower.q[:7]))[0]
            self.operator.update(t, self.leader, visible_cue, seen)
        self.leader.step(self.operator.hand_wrench(t, self.leader), follower.tau_ext)
        self._prev_policy_q = policy_q
        self._label = np.r_[self.leader.q, self.operator.plan.gripper]
        return JointCommand(policy_q, command.gripper)

    def label(self) -> np.ndarray:
        """(8,): the operator's desired arm joints, rad, and gripper opening, m."""
        return self._label.copy()

    @property
    def finished(self) -> bool:
        """The policy is done, or the operator judged the task over (it let go and left)."""
        return self.policy.finished or self.operator.finished

    @property
    def phase(self) -> str:
        return f"shadow-{self.operator.phase.value}"

    def leader_state(self) -> LeaderState:
        return self.leader.state()


def shadow_operator(
    policy: CommandSource,
    task: Task,
    visible: dict[str, float],
    operator_rng: np.random.Generator,
    config: TeleopConfig,
) -> ShadowOperator:
    """The task's operator (its plan from the visible placement, ``operator_rng`` its style)
    labelling ``policy``'s rollout in shadow. It judges a click as when correcting: the
    policy, not its hand, moves the tool."""
    leader = Leader(task.tool, config.leader, config.timestep)
    operator = ScriptedOperator(task.plan(visible), operator_rng, role=Role.CORRECTION)
    return ShadowOperator(policy, leader, operator)
