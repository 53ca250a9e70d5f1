"""Demonstration recipes through the study at a toy scale: pools shared, results, resume."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from core.errors import ConfigError
from study.recipes.cost import RecipeCost
from study.recipes.demo_recipe import cell_name, run_demo_recipe, write_entry
from study.recipes.recipe import DemoRecipe
from study.study_config import StudyConfig
from tests.study.tiny_study import tiny_study

TASK = "flip_rocker_switch"


def _study(demos: int) -> StudyConfig:
    return tiny_study((TASK,), demos, methods=("backbone", "vt-bridge"))


def test_recipes_share_their_pool_write_costed_entries_and_resume(tmp_path: Path) -> None:
    lines: list[str] = []
    small = DemoRecipe(2)
    written = run_demo_recipe(small, TASK, tmp_path, _study(2), log=lines.append)
    assert [p.name for p in written] == ["demos-2_backbone.json", "demos-2_vt-bridge.json"]
    (entry,) = json.loads(written[1].read_text())
    assert entry["recipe"] == "demos-2" and entry["method"] == "vt-bridge"
    assert entry["cost"]["episodes"] == 2 and entry["cost"]["demo_seconds"] > 0
    assert entry["policy"] == "act" and entry["backbone"]["parameters"] > 0
    assert entry["backbone"]["train_seconds"] > 0 and entry["outcomes"][0]["added_seconds"] > 0
    trial = written[1].parent / entry["outcomes"][0]["file"]
    assert not Path(entry["outcomes"][0]["file"]).is_absolute() and trial.is_file()
    # A larger recipe reuses the pool's first episodes and records only the new one.
    pool = tmp_path / "pool/plain" / TASK
    first = {p.name: p.stat().st_mtime_ns for p in pool.glob("*.mcap")}
    lines.clear()
    run_demo_recipe(DemoRecipe(3), TASK, tmp_path, _study(3), log=lines.append)
    assert any("recording 1 of 3" in line for line in lines)
    assert all(pool.joinpath(n).stat().st_mtime_ns == t for n, t in first.items())
    # Run again: everything is there, nothing is recorded or trained again.
    lines.clear()
    again = run_demo_recipe(small, TASK, tmp_path, _study(2), log=lines.append)
    assert again == written and not any("recording" in line or "training" in line for line in lines)
    assert json.loads(written[1].read_text()) == [entry]


def test_a_disturbed_recipe_has_its_own_pool_and_name() -> None:
    recipe = DemoRecipe.parse(50, "approach:0.0075,press:0.3")
    assert recipe.name == "disturb-approach0.0075+press0.3-50"
    assert recipe.kind == "disturb-approach0.0075+press0.3"
    assert DemoRecipe.parse(25, None).name == "demos-25"
    with pytest.raises(ConfigError, match="at least 2"):
        DemoRecipe(1)


def test_an_entry_carries_its_backbones_size_and_training_time(tmp_path: Path) -> None:
    task = tmp_path / "cell" / TASK
    (task / "trials").mkdir(parents=True)
    outcome = {"seed": 100000, "strict": True, "loose": True, "duration": 1.0}
    outcome |= {"file": "trials/t.mcap", "chunk_seconds": 0.04, "added_seconds": 0.001}
    entry = {"task": TASK, "method": "vt-bridge", "trials": 1, "n_strict": 1, "n_loose": 1}
    (task / "eval_vt-bridge.json").write_text(json.dumps([{**entry, "outcomes": [outcome]}]))
    cost = RecipeCost(demo_seconds=10.0, episodes=2)
    # A backbone trained before the training time was recorded: that field is null.
    (task / "backbone").mkdir()
    (task / "backbone" / "vtb_backbone.json").write_text(json.dumps({"parameters": 1234}))
    diffusion = StudyConfig(tasks=(TASK,), policy="diffusion")
    path = write_entry(
        task / "eval_vt-bridge.json", tmp_path / "results", "demos-2", cost, diffusion
    )
    (written,) = json.loads(path.read_text())
    assert path.name == "demos-2-diffusion_vt-bridge.json" and written["policy"] == "diffusion"
    assert written["backbone"] == {"parameters": 1234, "train_seconds": None}
    assert written["outcomes"][0]["chunk_seconds"] == 0.04
    summary = {"parameters": 1234, "train_seconds": 61.5, "steps": 2}
    (task / "backbone" / "vtb_backbone.json").write_text(json.dumps(summary))
    path.unlink()
    path = write_entry(task / "eval_vt-bridge.json", tmp_path / "results", "demos-2", cost)
    assert json.loads(path.read_text())[0]["backbone"] == {
        "parameters": 1234,
        "train_seconds": 61.5,
    }


def test_a_fine_tuned_backbone_names_its_cell_and_entry(tmp_path: Path) -> None:
    recipe = DemoRecipe.parse(50, "approach:0.0075,press:0.3")
    scratch = StudyConfig(tasks=(TASK,), policy="smolvla")
    full = StudyConfig(tasks=(TASK,), policy="smolvla", init=str(tmp_path / "generalist"))
    lora = StudyConfig(tasks=(TASK,), policy="smolvla", init=str(tmp_path / "g"), peft=True)
    names = [cell_name(recipe, s.backbone_label) for s in (StudyConfig(), scratch, full, lora)]
    assert names == [recipe.name, *(f"{recipe.name}-smolvla{h}" for h in ("", "-init", "-lora"))]
    source = tmp_path / "eval_backbone.json"
    source.write_text(json.dumps([{"method": "backbone", "outcomes": []}]))
    target = write_entry(source, tmp_path / "results", recipe.name, RecipeCost(), lora)
    assert target.name == f"{recipe.name}-smolvla-lora_backbone.json"
    (entry,) = json.loads(target.read_text())
    assert entry["init"] == str((tmp_path / "g").resolve()) and entry["peft"] is True
    with pytest.raises(ConfigError, match="--peft.*--init"):
        StudyConfig(tasks=(TASK,), policy="smolvla", peft=True)
