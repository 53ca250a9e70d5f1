"""DAgger with the operator labelling in shadow, at a toy scale: labels, retraining, resume."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from core.errors import ConfigError
from dataset.sources import read_sources
from recorder.reader import read_episode
from study.recipes.operator_dagger import OperatorDagger, Retrain, run_operator_dagger
from tests.study.recipes.test_demo_recipe import TASK, _study


def test_a_round_labels_its_rollouts_retrains_and_resumes(start: Path, tmp_path: Path) -> None:
    study = _study(2)
    cfg = OperatorDagger(TASK, start, rounds=1, episodes=1, max_duration=1.0)
    lines: list[str] = []
    written = run_operator_dagger(cfg, tmp_path / "dagger", study, log=lines.append)
    assert [p.name for p in written] == [
        "dagger-operator-r1_backbone.json",
        "dagger-operator-r1_vt-bridge.json",
    ]
    base = tmp_path / "dagger/round_1" / TASK
    (rollout,) = base.glob("rollouts/*.mcap")
    ep = read_episode(rollout, images=False)
    assert ep.label is not None and len(ep.label) == len(ep)  # a label on every frame
    assert ep.header is not None and ep.header.policy["labeller"] == "operator"
    sources = read_sources(base / "lerobot")
    assert len(sources) >= 2  # demonstrations and the labelled rollout, in one dataset
    assert (base / "backbone").is_dir() and not (base / "backbone").is_symlink()  # retrained
    (entry,) = json.loads(written[1].read_text())
    assert entry["recipe"] == "dagger-operator-r1"
    assert entry["cost"]["labelling_seconds"] == pytest.approx(ep.outcome.duration)
    assert entry["cost"]["demo_seconds"] > 0
    lines.clear()
    again = run_operator_dagger(cfg, tmp_path / "dagger", study, log=lines.append)
    assert again == written and not any("training" in line for line in lines)
    with pytest.raises(ConfigError, match="--episodes 1, not 2"):
        run_operator_dagger(replace(cfg, episodes=2), tmp_path / "dagger", study)


def test_retraining_one_side_carries_the_other_over(start: Path, tmp_path: Path) -> None:
    study = _study(2)
    cfg = OperatorDagger(TASK, start, 1, 1, Retrain.ADAPTER, max_duration=1.0)
    run_operator_dagger(cfg, tmp_path / "adapter_only", study, log=lambda s: None)
    base = tmp_path / "adapter_only/round_1" / TASK
    assert (base / "backbone").is_symlink() and (base / "backbone").resolve() == (
        start / "backbone"
    ).resolve()
    assert not (base / "adapter_desired").is_symlink()
