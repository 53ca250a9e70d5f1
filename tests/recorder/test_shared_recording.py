"""Shared-control recordings: the new topics and metadata round trip, and the export columns."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from dataset.export import export
from dataset.features import ACTION, INTERVENING, POLICY_COMMAND, lerobot_features
from recorder.reader import read_episode
from recorder.record import record_episode
from teleop.config import CameraConfig, TeleopConfig
from teleop.operator.intervention import InterventionTrigger
from teleop.operator.scripted import ScriptedOperator
from teleop.operator.shared_control import SharedControl
from teleop.robot.leader import Leader
from teleop.sample import Sample
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import QUICK_STYLE, SwaySource
from viewer.markers import episode_markers

CONFIG = TeleopConfig(max_duration=1.5, camera=CameraConfig(width=64, height=48))
POLICY = {"backbone": "sway", "adapter": "", "correct": "true"}


@pytest.fixture(scope="module")
def shared_recording(tmp_path_factory) -> tuple[Path, list[Sample]]:
    path = tmp_path_factory.mktemp("shared") / "pump_bottle_000004.mcap"

    def make(task, visible, seed):
        plan = task.plan(visible)
        leader = Leader(task.tool, CONFIG.leader, CONFIG.timestep)
        operator = ScriptedOperator(plan, episode_rngs(seed)[1])
        return SharedControl(SwaySource(), leader, operator, InterventionTrigger(plan, QUICK_STYLE))

    samples: list[Sample] = []
    with Episode("pump_bottle", 4, CONFIG, source_factory=make) as episode:
        original = episode.samples

        def keep(**kwargs):
            for sample in original(**kwargs):
                samples.append(sample)
                yield sample

        episode.samples = keep  # type: ignore[method-assign]
        record_episode(episode, path, source="sway", policy=POLICY)
    return path, samples


def test_policy_command_correction_and_intervening_round_trip(shared_recording) -> None:
    path, samples = shared_recording
    ep = read_episode(path, images=False)
    assert ep.policy_command is not None and ep.correction is not None
    assert len(ep) == len(samples)
    np.testing.assert_allclose(ep.policy_command, [s.shared.policy_command for s in samples])
    np.testing.assert_allclose(ep.correction, [s.shared.correction for s in samples])
    np.testing.assert_array_equal(ep.intervening, [s.shared.intervening for s in samples])
    # /follower/joint_command stays what the follower tracked: the policy plus the correction.
    np.testing.assert_allclose(ep.q_des, ep.policy_command[:, :7] + ep.correction[:, :7])
    assert ep.intervening.any() and not ep.intervening.all()
    assert ep.header.policy == POLICY
    out = ep.outcome
    assert out.interventions == 1
    assert out.intervened_fraction == pytest.approx(ep.intervening.mean())


def test_the_viewer_marks_the_intervention_spans(shared_recording) -> None:
    path, _ = shared_recording
    ep = read_episode(path, images=False)
    texts = [(m.time, m.text) for m in episode_markers(ep)]
    starts = [t for t, text in texts if text == "operator intervenes"]
    first = int(np.argmax(ep.intervening))
    assert starts == [pytest.approx(float(ep.time[first]))]


def test_teleop_recordings_have_no_shared_fields(recordings) -> None:
    ep = read_episode(recordings / "pump_bottle_000001.mcap", images=False)
    assert ep.policy_command is None and ep.intervening is None
    assert ep.header.policy == {}
    assert ep.outcome is not None and ep.outcome.interventions is None
    assert ep.outcome.intervened_fraction is None


def test_export_adds_the_columns_for_shared_recordings_only(shared_recording, tmp_path) -> None:
    path, _ = shared_recording
    root = tmp_path / "ds"
    export([path], root, include_incomplete=True, log=lambda line: None, progress=False)
    features = json.loads((root / "meta/info.json").read_text())["features"]
    assert features[POLICY_COMMAND]["shape"] == [8] and INTERVENING in features
    table = pq.read_table(next((root / "data").rglob("*.parquet"))).to_pydict()
    ep = read_episode(path, images=False)
    np.testing.assert_allclose(np.array(table[POLICY_COMMAND]), ep.policy_command, atol=1e-6)
    np.testing.assert_array_equal(np.array(table[INTERVENING]).reshape(-1), ep.intervening)
    action = np.array(table[ACTION])
    np.testing.assert_allclose(action[:, :7], ep.q_des, atol=1e-6)
    plain = lerobot_features(48, 64)  # what a teleoperation export is created with
    assert POLICY_COMMAND not in plain and INTERVENING not in plain
