"""A kept operator-labelled DAgger loop goes on from a machine that has only the kept folder:
its rounds come back without training or evaluating again, every recording made again is
compared with its kept digest, and one that differs is said and listed."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from core.errors import ConfigError, InputFileError
from study.recipes.kept_rounds import DEMOS, ROLLOUTS, restore, round_folder
from study.recipes.operator_dagger import (
    DIFFER,
    STATE_FILE,
    OperatorDagger,
    run_operator_dagger,
)
from tests.study.recipes.test_demo_recipe import TASK, _study


def test_a_kept_loop_goes_on_elsewhere(start: Path, tmp_path: Path) -> None:
    here = tmp_path / "start"
    shutil.copytree(start, here, symlinks=True)
    out, keep = tmp_path / "loop", tmp_path / "kept"
    cfg = OperatorDagger(TASK, here, rounds=1, episodes=1, max_duration=1.0)
    study = _study(2)
    first = run_operator_dagger(cfg, out, study, keep=keep, log=lambda s: None)
    entries = {p.name: json.loads(p.read_text()) for p in first}
    demos = json.loads((round_folder(keep, 0) / DEMOS).read_text())
    assert [row["file"] for row in demos] == sorted(p.name for p in (here / "demos").iterdir())
    kept_1 = round_folder(keep, 1)
    assert (kept_1 / "backbone" / "model.safetensors").is_file()
    assert not (kept_1 / "backbone" / "training_state").exists()  # no optimiser kept
    assert sorted(p.name for p in kept_1.glob("eval_*.json")) == [
        "eval_backbone.json",
        "eval_vt-bridge.json",
    ]
    (rollout,) = json.loads((kept_1 / ROLLOUTS).read_text())
    rollout["digest"] = "0" * 64  # as if another machine had recorded it otherwise
    (kept_1 / ROLLOUTS).write_text(json.dumps([rollout]))

    shutil.rmtree(here)  # a new machine: only the kept folder is there
    shutil.rmtree(out)
    lines: list[str] = []
    again = run_operator_dagger(cfg, out, study, keep=keep, log=lines.append)
    assert {p.name: json.loads(p.read_text()) for p in again} == entries
    ran = (f"[{TASK}] training", f"[{TASK}] evaluating", "exporting")
    assert [line for line in lines if line.startswith(ran) or ran[2] in line] == []
    assert "[round 1] evaluated already: its results are read back" in lines
    assert sorted(p.name for p in (here / "demos").iterdir()) == [r["file"] for r in demos]
    assert sum("recorded again (seed" in line for line in lines) == len(demos)
    assert any("not the same as the kept recording" in line for line in lines)
    state = json.loads((out / STATE_FILE).read_text())
    assert DIFFER not in state, "the demonstrations recorded again are the kept ones"
    (row,) = state["rounds"]
    assert row[DIFFER] == [rollout["file"]]

    lines.clear()  # and it goes on: round 2 trains from the restored round 1
    cfg2 = OperatorDagger(TASK, here, rounds=2, episodes=1, max_duration=1.0)
    written = run_operator_dagger(cfg2, out, study, keep=keep, log=lines.append)
    assert "dagger-operator-r2_vt-bridge.json" in {p.name for p in written}
    assert any("[round 2]" in line for line in lines)
    assert round_folder(keep, 2).is_dir()
    assert json.loads((keep / STATE_FILE).read_text())["rounds"][0][DIFFER] == [rollout["file"]]


@pytest.mark.parametrize(  # not a list, not rows, a row without its seed, truncated, empty
    "text", ['{"file": 1}', "[1, 2]", '[{"file": "a.mcap", "digest": "0"}]', "[", ""]
)
def test_a_damaged_kept_list_is_refused_by_name(tmp_path: Path, text: str) -> None:
    keep = tmp_path / "kept"
    round_folder(keep, 0).mkdir(parents=True)
    (round_folder(keep, 0) / DEMOS).write_text(text)
    with pytest.raises(InputFileError, match=DEMOS):
        restore(keep, TASK, tmp_path / "start", tmp_path / "loop", STATE_FILE, log=print)


def test_a_kept_loop_of_other_settings_is_refused_before_anything_is_restored(
    tmp_path: Path,
) -> None:
    keep, out, here = tmp_path / "kept", tmp_path / "loop", tmp_path / "start"
    cfg = OperatorDagger(TASK, here, rounds=1, episodes=1, max_duration=1.0)
    other = OperatorDagger(TASK, here, rounds=1, episodes=3, max_duration=1.0)
    round_folder(keep, 0).mkdir(parents=True)
    (keep / STATE_FILE).write_text(json.dumps({"settings": other.identity(), "rounds": []}))
    with pytest.raises(ConfigError, match="--episodes"):
        run_operator_dagger(cfg, out, _study(2), keep=keep, log=print)
    assert not out.exists() and not here.exists()
