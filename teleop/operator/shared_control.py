"""Shared control: a policy drives the follower, the operator rides the leader and corrects.

The policy (any :class:`CommandSource`) runs as in evaluation. The leader is servoed to the
follower's commanded joints, so the operator's hand rides along and feels the reflected
contact torque. When its :class:`~teleop.operator.intervention.InterventionTrigger` fires (the task
stalls or goes wrong, judged from the cue, the felt force, the seen tool and its plan), the
operator grips the leader: from then on the leader is carried along by the policy's change of
command and the hand's spring-damper pushes on top of it (the scripted operator's own contact
and regulation phases, restarted at contact). The follower's desired joints are the policy's
command plus that correction (leader minus policy). When the operator has released (or after
its longest intervention) it eases the correction out and hands back; an intervention that
ended in release means the operator judged the task over, and the episode finishes.
"""

from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np

from teleop.command_source import (
    CommandSource,
    FollowerReadout,
    JointCommand,
    LeaderState,
    SharedControlState,
)
from teleop.config import TeleopConfig
from teleop.operator.felt_click import Role
from teleop.operator.intervention import InterventionTrigger, Reason, TriggerStyle
from teleop.operator.policy_driven import PolicyDriven
from teleop.operator.scripted import UPDATE_PERIOD, Phase, ScriptedOperator
from teleop.robot.leader import Leader
from teleop.robot.observer import wrench_from_torques

if TYPE_CHECKING:  # the tasks hand the operator its plan; it needs no more of them
    from teleop.tasks.base import Task

TRIGGER_STREAM = 0x7D1
"""Spawn key of the trigger's seeded stream, apart from the operator's own."""


class Mode(StrEnum):
    PASSIVE = "passive"
    INTERVENING = "intervening"
    HANDBACK = "handback"


class SharedControl(PolicyDriven):
    """``trigger`` None: a passive operator that never intervenes (plain policy rollouts with
    the leader riding along)."""

    def __init__(
        self,
        policy: CommandSource,
        leader: Leader,
        operator: ScriptedOperator,
        trigger: InterventionTrigger | None,
    ) -> None:
        self.policy = policy
        self.leader = leader
        self.operator = operator
        self.trigger = trigger
        self.mode = Mode.PASSIVE
        self.interventions: list[tuple[float, Reason]] = []
        """(start time s, reason) of each intervention."""
        self._state: SharedControlState | None = None
        self._prev_policy_q = np.zeros(7)
        self._delta = np.zeros(7)
        self._handback_from = np.zeros(7)
        self._mode_start = 0.0
        self._touched: float | None = None
        """s, when the intervening operator first felt the contact."""
        self._next_judge = 0.0
        self._released = False
        self._finished = False

    def reset(self, follower: FollowerReadout) -> None:
        self.policy.reset(follower)
        q = np.asarray(follower.q[:7], dtype=float)
        self.leader.reset(q)
        self.mode, self._mode_start, self._next_judge = Mode.PASSIVE, 0.0, 0.0
        self.interventions = []
        self._prev_policy_q = q.copy()
        self._delta = np.zeros(7)
        self._released = self._finished = False
        gripper = float(np.mean(np.asarray(follower.q)[7:9]))
        self._state = SharedControlState(np.r_[q, gripper], np.zeros(8), False)
        if self.trigger is not None:
            self.trigger.reset(0.0)

    def _seen_tool(self, follower: FollowerReadout) -> np.ndarray:
        return follower.tool_pose(np.asarray(follower.q[:7]))[0]

    def _judge(self, follower: FollowerReadout, cue: float) -> None:
        t = follower.time
        if self.trigger is None or self._released or t + 1e-9 < self._next_judge:
            return
        self._next_judge = t + UPDATE_PERIOD
        felt = wrench_from_torques(self.leader.jacobian, self.leader.feedback_torque, 1e-6)
        reason = self.trigger.observe(t, cue, float(felt[2]), self._seen_tool(follower))
        if reason is not None:
            # The hand grips the leader where it is (at the policy's command) and carries on
            # from its contact phase: descend until felt, then regulate as in a demonstration.
            self.leader.reset(self.leader.q.copy())
            self.operator.reset(self.leader, start=Phase.CONTACT)
            self.mode, self._mode_start, self._touched = Mode.INTERVENING, t, None
            self.interventions.append((t, reason))

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        t = follower.time
        command = self.policy.step(follower, visible_cue)
        policy_q = np.asarray(command.q_des, dtype=float)
        if self.mode is Mode.PASSIVE:
            self._judge(follower, visible_cue)
        if self.mode is Mode.INTERVENING:
            self.leader.ride(policy_q - self._prev_policy_q)
            if self.operator.due(t):
                self.operator.update(t, self.leader, visible_cue, self._seen_tool(follower))
            self.leader.step(self.operator.hand_wrench(t, self.leader), follower.tau_ext)
            self._delta = self.leader.q - policy_q
            released = self.operator.phase in (Phase.RETREAT, Phase.DONE)
            if self._touched is None and self.operator.phase is not Phase.CONTACT:
                self._touched = t  # the descent has its own end (it gives up below the site)
            longest = self.trigger.style.max_duration if self.trigger else 0.0
            if released or (self._touched is not None and t - self._touched >= longest):
                self._released = self._released or released
                self._handback_from = self._delta.copy()
                self.mode, self._mode_start = Mode.HANDBACK, t
        elif self.mode is Mode.HANDBACK:
            assert self.trigger is not None
            s = min((t - self._mode_start) / self.trigger.style.handback_time, 1.0)
            self._delta = (1.0 - s) * self._handback_from
            self.leader.servo(policy_q + self._delta, follower.tau_ext)
            if s >= 1.0:
                self.mode = Mode.PASSIVE
                self._finished = self._released
                self.trigger.rearm(t)
        else:
            self._delta = np.zeros(7)
            self.leader.servo(policy_q, follower.tau_ext)
        self._prev_policy_q = policy_q
        self._state = SharedControlState(
            policy_command=np.r_[policy_q, command.gripper],
            correction=np.r_[self._delta, 0.0],
            intervening=self.mode is not Mode.PASSIVE,
        )
        return JointCommand(policy_q + self._delta, command.gripper)

    @property
    def finished(self) -> bool:
        return self._finished or self.policy.finished

    @property
    def phase(self) -> str:
        if self.mode is Mode.PASSIVE:
            return f"policy-{self.policy.phase}" if self.policy.phase else "policy"
        return f"{self.mode.value}-{self.operator.phase.value}"

    def leader_state(self) -> LeaderState:
        return self.leader.state()

    def shared_state(self) -> SharedControlState | None:
        return self._state


def shared_control(
    policy: CommandSource,
    task: Task,
    visible: dict[str, float],
    seed: int,
    operator_rng: np.random.Generator,
    config: TeleopConfig,
    *,
    correct: bool,
) -> SharedControl:
    """The task's operator (its plan from the visible placement, ``operator_rng`` its style)
    riding a leader under ``policy``; ``correct`` False keeps it passive. The trigger's
    thresholds come from their own stream of ``seed``."""
    plan = task.plan(visible)
    leader = Leader(task.tool, config.leader, config.timestep)
    trigger = None
    if correct:
        style = TriggerStyle.draw(np.random.default_rng([seed, TRIGGER_STREAM]))
        trigger = InterventionTrigger(plan, style)
    operator = ScriptedOperator(plan, operator_rng, role=Role.CORRECTION)
    return SharedControl(policy, leader, operator, trigger)
