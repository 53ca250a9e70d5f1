"""The label gap of shadow rollouts: every frame counted once, contact frames apart, and a
recording without labels refused by name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.errors import InputFileError
from recorder.reader import read_episode
from recorder.record import record_episode
from study.recipes.label_gap import in_contact, label_gaps, render_label_gaps
from teleop.config import CameraConfig, TeleopConfig
from teleop.operator.shadow import shadow_operator
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import ShortPressSource

TASK = "pump_bottle"


def _rollout(path: Path) -> Path:
    config = TeleopConfig(max_duration=6.0, camera=CameraConfig(width=32, height=24))

    def make(task, visible, seed):
        plan = task.plan(visible)
        policy = ShortPressSource(
            np.asarray(plan.above), plan.contact_height, np.zeros(3), -0.004, 6.0
        )
        return shadow_operator(policy, task, visible, episode_rngs(seed)[1], config)

    with Episode(TASK, 3, config, source_factory=make) as episode:
        record_episode(episode, path, source="test-policy")
    return path


def test_every_frame_is_counted_once_and_contact_apart(tmp_path: Path) -> None:
    path = _rollout(tmp_path / "pump_bottle_000003.mcap")
    ep = read_episode(path, images=False)
    rows = label_gaps([path], TASK)
    assert sum(r.frames for r in rows) == len(ep)
    assert {r.phase for r in rows} <= set(ep.phase)
    touched = in_contact([path], TASK)
    assert touched is not None and touched.frames == int(np.sum(ep.contact)) > 0
    assert 0.0 <= touched.median_mm <= touched.p90_mm <= touched.max_mm
    assert touched.max_mm == max(r.max_mm for r in rows if r.contact)
    table = render_label_gaps(rows)
    assert table.count("\n") == len(rows) + 1


def test_a_recording_without_labels_is_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "pump_bottle_000003.mcap"
    config = TeleopConfig(max_duration=0.3, camera=CameraConfig(width=32, height=24))
    with Episode(TASK, 3, config) as episode:  # the scripted operator teleoperating: no labels
        record_episode(episode, path)
    with pytest.raises(InputFileError, match="no /operator/label") as caught:
        label_gaps([path], TASK)
    assert str(path) in str(caught.value)
