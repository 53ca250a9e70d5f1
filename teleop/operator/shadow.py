"""Expert labels on the policy's own states: the operator rides the leader in shadow.

The policy drives the follower as in evaluation; the follower tracks the policy's command alone.
The scripted operator grips the leader from the start and works through its task as if it
were in control: its hand's spring-damper pushes on the leader, which is carried along by the
policy's change of command (as when the operator corrects under shared control). The leader's
lead over the policy's command is the operator's correction, and the operator sees and feels
what that correction would do in shared control, to first order, and never takes over:

- **seen:** the follower's tool, moved by the correction's tool-point offset (a follower in
  free space tracks its command);
- **felt:** the follower's contact torque, plus the push its joint impedance would add for
  the correction's depth (``k_z * depth``, ``k_z`` the follower's tool-point stiffness along z
  from its joint stiffness, as against a rigid surface): while the follower touches, the depth
  below the policy's command (a lift above it eases the felt push, down to none); once it has
  left, the depth of the corrected tool below the height where the follower last touched (the
  operator expects the surface where it felt it).

Without this the operator's loops never see their effect: its sight correction and its force
regulation integrate an error the follower does not answer, and the label winds up tens of
centimetres from the robot. The rigid-surface push overstates what a soft object (the pump's
spring) would answer, so a label can stop short of the depth a correction would reach.
The leader's joints are the label, recorded at every frame (DAgger with the scripted operator
as the labeller; the simulated counterpart of a person correcting).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleop.command_source import CommandSource, FollowerReadout, JointCommand, LeaderState
from teleop.config import ARM_DOF, TeleopConfig
from teleop.operator.felt_click import Role
from teleop.operator.policy_driven import PolicyDriven
from teleop.operator.scripted import CONTACT_FELT, ScriptedOperator
from teleop.robot.leader import Leader
from teleop.robot.observer import wrench_from_torques

if TYPE_CHECKING:  # the tasks hand the operator its plan; it needs no more of them
    from teleop.tasks.base import Task


class ShadowOperator(PolicyDriven):
    """``policy`` drives; :meth:`label` is the operator's desired command at each step."""

    def __init__(
        self,
        policy: CommandSource,
        leader: Leader,
        operator: ScriptedOperator,
        joint_stiffness: np.ndarray,
    ) -> None:
        """``joint_stiffness`` (7,) Nm/rad: the follower's joint impedance (its push for a
        correction in contact)."""
        self.policy = policy
        self.leader = leader
        self.operator = operator
        self.joint_compliance = 1.0 / np.asarray(joint_stiffness, dtype=float)
        self._prev_policy_q = np.zeros(ARM_DOF)
        self._label = np.zeros(8)
        self._press = np.zeros(ARM_DOF)
        """Nm (7,): the correction's added push, in tau_ext's sign, held between updates."""
        self.correction = np.zeros(3)
        """m (3,): the leader's tool point less the policy's command's, at the last update."""
        self._surface: float | None = None
        """m: the follower's tool height when it last touched; None before it has."""

    def reset(self, follower: FollowerReadout) -> None:
        self.policy.reset(follower)
        q = np.asarray(follower.q[:7], dtype=float)
        self.leader.reset(q)
        self.operator.reset(self.leader)
        self._prev_policy_q = q.copy()
        self._label = np.r_[q, self.operator.plan.gripper]
        self._press[:] = 0.0
        self.correction[:] = 0.0
        self._surface = None

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        t = follower.time
        command = self.policy.step(follower, visible_cue)
        policy_q = np.asarray(command.q_des, dtype=float)
        self.leader.ride(policy_q - self._prev_policy_q)
        tau_ext = np.asarray(follower.tau_ext, dtype=float)
        if self.operator.due(t):
            self.correction = follower.tool_pose(self.leader.q)[0] - follower.tool_pose(policy_q)[0]
            tool = follower.tool_pose(np.asarray(follower.q[:ARM_DOF]))[0]
            seen = tool + self.correction
            self._press = self._pressed(tau_ext, float(tool[2]))
            self.operator.update(t, self.leader, visible_cue, seen)
        self.leader.step(self.operator.hand_wrench(t, self.leader), tau_ext + self._press)
        self._prev_policy_q = policy_q
        self._label = np.r_[self.leader.q, self.operator.plan.gripper]
        return JointCommand(policy_q, command.gripper)

    def _pressed(self, tau_ext: np.ndarray, tool_z: float) -> np.ndarray:
        """The follower's added push (7,), Nm, for the correction's depth; ``tool_z`` m is the
        follower's tool height."""
        jac = self.leader.jacobian
        gain = self.leader.config.feedback_gain
        normal = float(wrench_from_torques(jac, -gain * tau_ext, 1e-6)[2])
        k_z = 1.0 / float(jac[2] @ (self.joint_compliance * jac[2]))
        if normal > CONTACT_FELT:
            self._surface = tool_z
            depth = max(-float(self.correction[2]), -normal / (gain * k_z))
        elif self._surface is not None:
            depth = max(self._surface - (tool_z + float(self.correction[2])), 0.0)
        else:
            return np.zeros(ARM_DOF)
        # The leader reflects -gain * tau_ext: this tau lifts the felt normal by gain * k_z * depth.
        return -k_z * depth * jac[2]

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
    return ShadowOperator(policy, leader, operator, np.asarray(config.impedance.stiffness))
