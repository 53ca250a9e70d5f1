"""The expert-at-contact bound: the backbone drives until first contact, then the operator."""

from pathlib import Path

import numpy as np
import pytest

from adapter.policy import SlowFastPolicy
from dataset.backbone import Backbone
from dataset.backbones.hold import HoldBackbone
from dataset.contact import ContactDetector
from dataset.features import STATE
from recorder.reader import read_episode
from study.evaluation.evaluate import evaluate
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.expert_policy import ExpertAtContact
from study.methods.names import MethodName
from teleop.command_source import CommandSource
from teleop.config import TeleopConfig
from teleop.session import Episode, episode_rngs

DEMO = "pump_bottle_000001.mcap"
"""Recorded by the shared fixture: the operator touches the pump head at about 5 s."""


class ReplayBackbone(Backbone):
    """A fake backbone that replays a recording's commands: call i gives commands 50 i..50 i + 49
    (so on the recording's own seed it reaches the contact the operator made)."""

    def __init__(self, path: Path) -> None:
        ep = read_episode(path, images=False)
        self.actions = np.column_stack([ep.q_des, ep.gripper_command])
        self.horizon, self.calls, self.path = 50, 0, path

    @property
    def id(self) -> str:
        return f"replay:{self.path}"

    @property
    def input_keys(self) -> frozenset[str]:
        return frozenset({STATE})

    def predict_chunk(self, observation) -> np.ndarray:
        idx = np.minimum(np.arange(self.horizon) + self.horizon * self.calls, len(self.actions) - 1)
        self.calls += 1
        return self.actions[idx]


class Spy(CommandSource):
    """Steps the expert and, beside it, a reference backbone policy on the same readouts."""

    def __init__(self, expert: ExpertAtContact, reference: SlowFastPolicy) -> None:
        self.expert, self.reference, self.rows = expert, reference, []

    def reset(self, follower) -> None:
        self.expert.reset(follower)
        self.reference.reset(follower)

    def step(self, follower, visible_cue):
        force = float(np.linalg.norm(follower.wrench_ext[:3]))
        command = self.expert.step(follower, visible_cue)
        backbone = self.reference.step(follower, visible_cue)
        leader = self.expert.expert.leader.q.copy()
        phase = self.expert.phase
        self.rows.append((follower.time, force, command.q_des, backbone.q_des, leader, phase))
        return command

    @property
    def finished(self) -> bool:
        return self.expert.finished


def _policy(task, visible, backbone) -> SlowFastPolicy:
    return SlowFastPolicy(
        backbone, None, tool=task.tool, visible=visible, instruction=task.instruction, seed=1
    )


def test_the_operator_takes_over_once_at_first_contact(recordings) -> None:
    config = TeleopConfig(max_duration=6.5)
    holder = {}

    def factory(task, visible, seed):
        expert = ExpertAtContact(
            _policy(task, visible, ReplayBackbone(recordings / DEMO)),
            task.plan(visible),
            episode_rngs(seed)[1],
            tool=task.tool,
            config=config,
        )
        holder["spy"] = Spy(expert, _policy(task, visible, ReplayBackbone(recordings / DEMO)))
        return holder["spy"]

    with Episode("pump_bottle", 1, config, render=False, source_factory=factory) as episode:
        episode.run()
    spy = holder["spy"]
    expert = spy.expert
    assert expert.takeovers == 1 and expert.takeover_time is not None
    # First contact: the first 30 Hz tick whose estimated force exceeds the dataset threshold.
    on, next_tick, first = ContactDetector().on, 0.0, None
    for t, force, *_ in spy.rows:
        if t + 1e-9 >= next_tick:
            next_tick += 1 / 30
            if force > on:
                first = t
                break
    assert first is not None and first == pytest.approx(expert.takeover_time)
    before = [r for r in spy.rows if r[0] < expert.takeover_time]
    after = [r for r in spy.rows if r[0] >= expert.takeover_time]
    assert len(before) > 3000 and len(after) > 300
    for _, _, command, backbone, _, phase in before:
        assert phase == "backbone"
        np.testing.assert_array_equal(command, backbone)  # the backbone drives
    for _, _, command, _, leader, phase in after:
        assert phase.startswith("expert-")
        np.testing.assert_array_equal(command, leader)  # the operator drives, via the leader
    gap = max(float(np.abs(r[2] - r[3]).max()) for r in after)
    assert gap > 1e-3  # and it is not what the backbone would have commanded
    assert {r[5] for r in after} >= {"expert-regulate"}


def test_an_expert_at_contact_trial_runs_and_is_recorded(recordings, tmp_path) -> None:
    sources = []
    result = evaluate(
        MethodRun(MethodName.EXPERT_AT_CONTACT, ReplayBackbone(recordings / DEMO)),
        EvalSettings("pump_bottle", trials=1, seed=1, out=tmp_path, max_duration=6.0),
        on_trial=lambda outcome, source: sources.append(source),
    )
    assert result.method == "expert-at-contact"
    ep = read_episode(result.outcomes[0].file, images=False)
    assert ep.complete and ep.header.source == "expert-at-contact" and ep.leader_q is None
    switch = ep.phase.index(next(p for p in ep.phase if p != "backbone"))
    assert set(ep.phase[:switch]) == {"backbone"}
    assert all(p.startswith("expert-") for p in ep.phase[switch:])
    assert sources[0].takeovers == 1
    # A backbone that never touches anything keeps driving to the end.
    still = evaluate(
        MethodRun(MethodName.EXPERT_AT_CONTACT, HoldBackbone()),
        EvalSettings("pump_bottle", 1, 2, tmp_path, max_duration=0.5),
    )
    assert set(read_episode(still.outcomes[0].file, images=False).phase) == {"backbone"}
