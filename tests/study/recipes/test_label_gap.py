"""The label gap of shadow rollouts: every frame counted once, contact frames apart, the
per-rollout offsets agreeing with the distances and pointing where the label asks to go, and a
recording without labels refused by name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.errors import InputFileError
from recorder.reader import read_episode
from recorder.record import record_episode
from study.recipes.label_gap import (
    frame_gaps,
    in_contact,
    label_gaps,
    label_offsets,
    render_label_gaps,
    render_label_offsets,
)
from teleop.config import CameraConfig, TeleopConfig
from teleop.session import Episode
from tests.study.recipes.shadow_rollout import TASK, short_press_rollout


def test_every_frame_is_counted_once_and_contact_apart(tmp_path: Path) -> None:
    path = short_press_rollout(tmp_path / "pump_bottle_000003.mcap")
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


def test_offsets_agree_with_the_distances_and_a_short_press_is_asked_to_go_deeper(
    tmp_path: Path,
) -> None:
    path = short_press_rollout(tmp_path / "pump_bottle_000003.mcap")
    offsets = label_offsets([path], TASK)
    gaps = frame_gaps([path], TASK)
    assert {(r.phase, r.contact) for r in offsets} == set(gaps)
    for row in offsets:
        assert row.file == path.name and row.frames == len(gaps[(row.phase, row.contact)])
        assert row.median_mm == pytest.approx(float(np.median(gaps[(row.phase, row.contact)])))
    # the stand-in policy holds 4 mm into the pump, far short of its force: pressing on, the
    # label lies below the command
    pressing = [r for r in offsets if r.contact and r.phase.endswith("regulate")]
    assert pressing and all(r.median_xyz_mm[2] < -1.0 for r in pressing)
    assert render_label_offsets(offsets).count("\n") == len(offsets) + 1


def test_a_recording_without_labels_is_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "pump_bottle_000003.mcap"
    config = TeleopConfig(max_duration=0.3, camera=CameraConfig(width=32, height=24))
    with Episode(TASK, 3, config) as episode:  # the scripted operator teleoperating: no labels
        record_episode(episode, path)
    with pytest.raises(InputFileError, match="no /operator/label") as caught:
        label_gaps([path], TASK)
    assert str(path) in str(caught.value)
