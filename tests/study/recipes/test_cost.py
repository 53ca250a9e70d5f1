"""A recipe's operator cost, counted from its recordings."""

from __future__ import annotations

from pathlib import Path

import pytest

from core.errors import InputFileError
from recorder.reader import read_episode
from study.recipes.cost import RecipeCost, recording_cost
from tests.recorder.helpers import SHORT, record_short


def test_demonstrations_count_their_seconds_and_failures(tmp_path: Path) -> None:
    for seed in (1, 2):
        record_short(tmp_path / f"pump_bottle_{seed:06d}.mcap", seed=seed, config=SHORT)
    cost = recording_cost([tmp_path])
    durations = [read_episode(p, images=False).outcome.duration for p in tmp_path.glob("*.mcap")]
    assert cost.demo_seconds == pytest.approx(sum(durations))
    assert cost.episodes == 2 and cost.labelling_seconds == 0 == cost.intervention_seconds
    assert cost.thrown_away == 2  # cut at 2.5 s: no strict success, the export leaves them out
    assert cost.operator_hours == pytest.approx(sum(durations) / 3600)


def test_costs_add_and_round_trip() -> None:
    a = RecipeCost(10.0, 2.0, 1.0, 3, 1)
    b = RecipeCost(5.0, 0.0, 4.0, 2, 0)
    total = a + b
    assert total == RecipeCost(15.0, 2.0, 5.0, 5, 1)
    assert total.operator_seconds == 22.0
    assert RecipeCost.from_dict(total.to_dict()) == total


def test_an_unfinished_recording_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="no episode files"):
        recording_cost([tmp_path])
