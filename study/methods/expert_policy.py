"""A bound: the backbone until first contact, then the scripted operator through a leader.

Before contact the follower's command is the backbone's (the slow-fast policy with no
adapter). At the first 30 Hz tick whose estimated tool force exceeds the residual datasets'
contact threshold (``dataset.contact.ContactDetector.on``, 3 N), a leader arm is placed at the
follower's current desired joints and the task's scripted operator takes over from its
contact phase: it feels the contact through the leader, regulates the force (and steers the
tool by sight, as it does in a demonstration), releases and retreats. The switch happens
once. The operator reads what it reads in teleoperation: the visible placement and cue, and
the reflected torque; never the hidden parameters. So the bound answers: what could a perfect
contact policy add from where the backbone arrives? The leader's own channels are not
recorded (a trial records the follower only).
"""

from __future__ import annotations

import numpy as np

from adapter.policy import CONTROL_RATE, SlowFastPolicy
from dataset.contact import ContactDetector
from study.methods.names import MethodName
from teleop.command_source import FollowerReadout, JointCommand
from teleop.config import TeleopConfig
from teleop.operator.plan import OperatorPlan
from teleop.operator.policy_driven import PolicyDriven
from teleop.operator.scripted import Phase, ScriptedOperator
from teleop.operator.teleop_source import TeleopSource
from teleop.robot.leader import Leader
from teleop.robot.panda_model import ToolSpec

METHOD = MethodName.EXPERT_AT_CONTACT


class ExpertAtContact(PolicyDriven):
    def __init__(
        self,
        policy: SlowFastPolicy,
        plan: OperatorPlan,
        operator_rng: np.random.Generator,
        *,
        tool: ToolSpec,
        config: TeleopConfig,
        contact: ContactDetector | None = None,
        name: str = METHOD,
    ) -> None:
        """``policy`` drives before contact; ``plan`` is the task's operator plan from the
        visible variation; ``operator_rng`` the operator's own seeded stream."""
        self.policy = policy
        leader = Leader(tool, config.leader, config.timestep)
        self.expert = TeleopSource(leader, ScriptedOperator(plan, operator_rng))
        self.threshold = (contact or ContactDetector()).on
        """N, the estimated tool force norm that counts as first contact."""
        self.name = name
        self.takeover_time: float | None = None
        """s, when the operator took over (None: the backbone never touched)."""
        self.takeovers = 0
        self._next_check = 0.0
        self._last: JointCommand | None = None

    def reset(self, follower: FollowerReadout) -> None:
        self.policy.reset(follower)
        self.takeover_time, self.takeovers, self._next_check = None, 0, 0.0
        q = np.asarray(follower.q)
        self._last = JointCommand(q[:7].copy(), float(q[7:9].mean()))

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        if self.takeover_time is None and follower.time + 1e-9 >= self._next_check:
            # At the backbone's 30 Hz ticks, as the datasets flag contact on 30 Hz samples.
            self._next_check += 1.0 / CONTROL_RATE
            if float(np.linalg.norm(np.asarray(follower.wrench_ext)[:3])) > self.threshold:
                self._take_over(follower)
        if self.takeover_time is None:
            self._last = self.policy.step(follower, visible_cue)
            return self._last
        return self.expert.step(follower, visible_cue)

    def _take_over(self, follower: FollowerReadout) -> None:
        assert self._last is not None
        leader, operator = self.expert.leader, self.expert.operator
        leader.reset(self._last.q_des)  # the command stays continuous at the switch
        # It has arrived: skip the approach; the operator descends until it feels the contact
        # through the leader, then regulates.
        operator.reset(leader, start=Phase.CONTACT)
        self.takeover_time = follower.time
        self.takeovers += 1

    @property
    def finished(self) -> bool:
        return self.takeover_time is not None and self.expert.finished

    @property
    def phase(self) -> str:
        if self.takeover_time is None:
            return "backbone"
        return f"expert-{self.expert.phase}"
