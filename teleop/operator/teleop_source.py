"""Bilateral teleoperation as a command source: position forward, force back."""

from __future__ import annotations

import numpy as np

from teleop.command_source import CommandSource, FollowerReadout, JointCommand, LeaderState
from teleop.operator.scripted import ScriptedOperator
from teleop.robot.leader import Leader


class TeleopSource(CommandSource):
    """The follower's desired joints are the leader's joints; the leader receives
    -k_fb * the follower's tau_ext_hat; the scripted operator's hand back-drives the leader."""

    def __init__(self, leader: Leader, operator: ScriptedOperator) -> None:
        self.leader = leader
        self.operator = operator

    def reset(self, follower: FollowerReadout) -> None:
        self.leader.reset(np.asarray(follower.q[:7]))
        self.operator.reset(self.leader)

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        t = follower.time
        if self.operator.due(t):
            seen = follower.tool_pose(follower.q[:7])[0]
            self.operator.update(t, self.leader, visible_cue, seen)
        self.leader.step(self.operator.hand_wrench(t, self.leader), follower.tau_ext)
        return JointCommand(self.leader.q.copy(), self.operator.plan.gripper)

    @property
    def finished(self) -> bool:
        return self.operator.finished

    @property
    def phase(self) -> str:
        return self.operator.phase.value

    def leader_state(self) -> LeaderState:
        return self.leader.state()
