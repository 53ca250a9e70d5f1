"""The whole studio on a task from a plugin: the fifth task (``examples/vtb_touch_latch``)
through a plain and a disturbed recipe cell at a toy scale, then the report with its column."""

from __future__ import annotations

import json
import os
from pathlib import Path

from study.recipes.demo_recipe import run_demo_recipe
from study.recipes.recipe import DemoRecipe
from teleop.tasks.registry import REFERENCES_ENV, TASKS
from tests.study.tiny_study import tiny_study
from vtb.cli import main

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "vtb_touch_latch"
REFERENCE = "vtb_touch_latch.task:TouchLatchBox"


def test_a_plugin_task_runs_through_recipes_and_the_report(monkeypatch, tmp_path) -> None:
    monkeypatch.syspath_prepend(str(EXAMPLE))
    path = os.environ.get("PYTHONPATH", "")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in (str(EXAMPLE), path) if p))
    monkeypatch.setenv(REFERENCES_ENV, "")
    task = TASKS.create(REFERENCE).name  # the reference is kept for the lookups by name
    assert task == "touch_latch"
    study = tiny_study((task,), methods=("backbone", "vt-bridge"))
    written = []
    for recipe in (DemoRecipe(2), DemoRecipe.parse(2, "approach:0.0075,press:0.3")):
        written += run_demo_recipe(recipe, task, tmp_path, study, log=lambda line: None)
    names = sorted(p.name for p in written)
    assert names == [
        "demos-2_backbone.json",
        "demos-2_vt-bridge.json",
        "disturb-approach0.0075+press0.3-2_backbone.json",
        "disturb-approach0.0075+press0.3-2_vt-bridge.json",
    ]
    for p in written:
        (entry,) = json.loads(p.read_text())
        assert entry["task"] == task and entry["trials"] == 1
    assert (tmp_path / "pool/disturb-approach0.0075+press0.3" / task).is_dir()
    table = tmp_path / "tables.md"
    assert main(["report", *map(str, written), "--out", str(table)]) == 0
    assert "touch_latch" in table.read_text()
