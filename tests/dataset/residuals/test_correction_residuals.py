"""Residual targets from correction episodes: corrected desired minus the backbone's chunk."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import ConfigError
from dataset.backbones.hold import HoldBackbone
from dataset.features import ACTION, STATE, episode_frames
from dataset.residuals.build import build_episode, passive_keep
from dataset.residuals.config import ResidualConfig
from recorder.reader import read_episode
from recorder.record import record_episode
from teleop.config import TeleopConfig
from teleop.operator.intervention import InterventionTrigger
from teleop.operator.scripted import ScriptedOperator
from teleop.operator.shared_control import SharedControl
from teleop.robot.leader import Leader
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import QUICK_STYLE, SwaySource

H = 10


@pytest.fixture(scope="module")
def correction(tmp_path_factory):
    """A correction episode long enough for the intervening operator to reach the pump."""
    path = tmp_path_factory.mktemp("corr") / "pump_bottle_000005.mcap"
    config = TeleopConfig(max_duration=11.0)

    def make(task, visible, seed):
        plan = task.plan(visible)
        leader = Leader(task.tool, config.leader, config.timestep)
        operator = ScriptedOperator(plan, episode_rngs(seed)[1])
        return SharedControl(SwaySource(), leader, operator, InterventionTrigger(plan, QUICK_STYLE))

    with Episode("pump_bottle", 5, config, render=False, source_factory=make) as episode:
        record_episode(episode, path)
    ep = read_episode(path, images=False)
    frames = episode_frames(ep)
    observations = [{STATE: s, "task": frames.task} for s in frames.values[STATE]]
    return ep, frames.values, observations


def test_targets_are_the_corrected_command_minus_the_chunk(correction) -> None:
    ep, arrays, observations = correction
    config = ResidualConfig(window=5, horizon=H)
    res = build_episode(HoldBackbone(H), observations, arrays, config, None)
    corrected = np.column_stack(
        [ep.policy_command[:, :7] + ep.correction[:, :7], ep.gripper_command]
    )
    np.testing.assert_allclose(arrays[ACTION], corrected, atol=1e-5)  # the export's action
    contact = config.contact(arrays["observation.wrench"])
    assert contact.any() and ep.intervening[contact].any()  # the operator corrected in contact
    n = len(ep)
    for c, t in enumerate(res.start):
        chunk = np.tile(arrays[STATE][t], (H, 1))  # hold:H
        np.testing.assert_allclose(res.chunks[c], chunk)
        for k in range(H):
            f = t + k
            if f >= n:
                assert np.isnan(res.targets[c, k]).all()
            elif contact[f]:
                np.testing.assert_allclose(res.targets[c, k], corrected[f] - chunk[k], atol=1e-5)
            else:
                np.testing.assert_array_equal(res.targets[c, k], 0.0)
    corrected_part = [
        res.targets[c, k]
        for c, t in enumerate(res.start)
        for k in range(H)
        if t + k < n and contact[t + k] and ep.intervening[t + k]
    ]
    assert np.abs(np.array(corrected_part)).max() > 1e-3  # the correction is in the targets


def test_passive_frames_are_thinned_to_the_weight(correction) -> None:
    ep, arrays, observations = correction
    flags = ep.intervening
    keep = passive_keep(flags, 0.0, 0)
    np.testing.assert_array_equal(keep, flags)  # corrections alone
    assert passive_keep(flags, 1.0, 0) is None
    res = build_episode(
        HoldBackbone(H), observations, arrays, ResidualConfig(window=5, horizon=H), None, keep
    )
    for c, t in enumerate(res.start):
        for k in range(H):
            if t + k < len(ep):
                assert np.isnan(res.targets[c, k, 0]) == (not flags[t + k])
    # The weight is a keep probability: measured on many passive frames it is met.
    many = np.zeros(20000, dtype=bool)
    for weight in (0.1, 0.5):
        share = passive_keep(many, weight, 3).mean()
        assert abs(share - weight) < 0.02
    with pytest.raises(ConfigError):
        ResidualConfig(passive_weight=1.5)
