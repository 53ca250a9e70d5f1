"""A policy-driven source hands the session's camera feed to its policy, and every source in
which a policy drives with an operator riding along is one."""

import numpy as np
import pytest

from study.methods.expert_policy import ExpertAtContact
from teleop.command_source import CommandSource, FollowerReadout, JointCommand
from teleop.operator.policy_driven import PolicyDriven
from teleop.operator.shadow import ShadowOperator
from teleop.operator.shared_control import SharedControl


class _Policy(CommandSource):
    def __init__(self) -> None:
        self.cameras = None

    def reset(self, follower: FollowerReadout) -> None:
        pass

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        return JointCommand(np.zeros(7), 0.0)


class _Rider(PolicyDriven):
    def __init__(self, policy: CommandSource) -> None:
        self.policy = policy

    reset = _Policy.reset
    step = _Policy.step


def test_the_feed_reaches_the_policy() -> None:
    policy = _Policy()
    rider = _Rider(policy)
    assert rider.cameras is None

    def feed() -> dict[str, np.ndarray]:
        return {"front": np.zeros((2, 2, 3), np.uint8)}

    rider.cameras = feed
    assert policy.cameras is feed and rider.cameras is feed
    rider.cameras = None
    assert policy.cameras is None


def test_a_policy_without_cameras_gives_no_feed() -> None:
    class Blind(_Policy):
        def __init__(self) -> None:
            pass

    assert _Rider(Blind()).cameras is None


@pytest.mark.parametrize("source", [ShadowOperator, SharedControl, ExpertAtContact])
def test_every_policy_driven_source_is_one(source: type) -> None:
    assert issubclass(source, PolicyDriven)
