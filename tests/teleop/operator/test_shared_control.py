"""Shared control: a passive operator rides along; an intervening one adds its correction."""

from __future__ import annotations

import dataclasses

import numpy as np

from teleop.config import HOME_Q, TeleopConfig
from teleop.operator.intervention import InterventionTrigger, TriggerStyle
from teleop.operator.scripted import ScriptedOperator
from teleop.operator.shared_control import SharedControl, shared_control
from teleop.robot.leader import Leader
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import QUICK_STYLE, SwaySource

TASK = "pump_bottle"


def _samples(factory, duration: float):
    config = TeleopConfig(max_duration=duration)
    with Episode(TASK, 3, config, render=False, source_factory=factory(config)) as episode:
        return list(episode.samples()), episode


def test_passive_operator_rides_and_the_follower_does_what_the_policy_commands() -> None:
    def factory(config):
        return lambda task, visible, seed: shared_control(
            SwaySource(), task, visible, seed, episode_rngs(seed)[1], config, correct=False
        )

    samples, _ = _samples(factory, 1.5)
    moved = 0.0
    for s in samples[1:]:
        shared = s.shared
        assert shared is not None and not shared.intervening
        np.testing.assert_array_equal(s.q_des, shared.policy_command[:7])
        assert s.gripper_command == shared.policy_command[7]
        np.testing.assert_array_equal(shared.correction, np.zeros(8))
        np.testing.assert_allclose(s.leader.q, s.q_des, atol=1e-12)  # the leader follows
        assert np.allclose(s.leader.hand_wrench, 0.0)
        moved = max(moved, float(np.abs(s.q_des - np.asarray(HOME_Q)).max()))
    assert moved > 0.05  # the policy did move, so following it is not trivial


def test_an_intervention_adds_the_operators_delta() -> None:
    def factory(config):
        def make(task, visible, seed):
            plan = task.plan(visible)
            leader = Leader(task.tool, config.leader, config.timestep)
            operator = ScriptedOperator(plan, episode_rngs(seed)[1])
            trigger = InterventionTrigger(plan, QUICK_STYLE)
            return SharedControl(SwaySource(), leader, operator, trigger)

        return make

    samples, episode = _samples(factory, 2.0)
    flags = [s.shared.intervening for s in samples]
    assert not flags[0] and any(flags)
    first = flags.index(True)
    assert 0.3 <= samples[first].time <= 0.4  # the idle trigger, judged at 100 Hz
    assert episode.source.interventions[0][1] == "idle"
    largest = 0.0
    for s in samples:
        shared = s.shared
        np.testing.assert_allclose(
            s.q_des, shared.policy_command[:7] + shared.correction[:7], atol=1e-12
        )
        if shared.intervening:
            np.testing.assert_allclose(s.leader.q, s.q_des, atol=1e-12)
            largest = max(largest, float(np.abs(shared.correction).max()))
        else:
            np.testing.assert_array_equal(shared.correction, np.zeros(8))
    assert largest > 0.01  # rad: the operator descends and steers, the policy only sways


def test_trigger_styles_vary_with_the_seed() -> None:
    a = TriggerStyle.draw(np.random.default_rng(1))
    b = TriggerStyle.draw(np.random.default_rng(2))
    assert a != b
    for style in (a, b):
        assert 1.5 <= style.stall_time <= 3.0
    assert dataclasses.asdict(a) == dataclasses.asdict(TriggerStyle.draw(np.random.default_rng(1)))
