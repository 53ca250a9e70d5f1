"""The committed results open anywhere: no JSON under ``results/`` holds an absolute path, and
the evaluation stores each trial's recording relative to its JSON file."""

from __future__ import annotations

import json
import re
from pathlib import Path

from study.evaluation.eval_result import EvalResult, TrialOutcome, trial_path, write_results

ROOT = Path(__file__).resolve().parent.parent
ABSOLUTE = re.compile(r"^(?:[a-z]+:)?(?:/|~|[A-Za-z]:[\\/])")
"""A path from the file system's root or a home folder, also behind a spec prefix (``lerobot:``)."""


def _strings(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from _strings(v)
    elif isinstance(value, str):
        yield value


def test_no_results_json_holds_an_absolute_path() -> None:
    files = sorted((ROOT / "results").rglob("*.json"))
    assert files
    found = [
        f"{path.relative_to(ROOT)}: {s}"
        for path in files
        for s in _strings(json.loads(path.read_text()))
        if ABSOLUTE.match(s)
    ]
    assert found == []


def test_the_pattern_sees_absolute_paths() -> None:
    for s in ("/work/runs/x.mcap", "lerobot:/work/backbone", "~/x", "C:\\runs\\x"):
        assert ABSOLUTE.match(s), s
    for s in ("trials/x.mcap", "lerobot:backbone", "../adapter", "hold:50", "pump_bottle"):
        assert not ABSOLUTE.match(s), s


def test_trial_files_are_stored_relative_to_the_json(tmp_path) -> None:
    recording = tmp_path / "study" / "trials" / "pump_bottle_100000_backbone.mcap"
    result = EvalResult("pump_bottle", "backbone", 1, 1, 1)
    result.outcomes = [TrialOutcome(100000, True, True, 9.0, str(recording))]
    path = tmp_path / "study" / "eval_backbone.json"
    path.parent.mkdir()
    write_results([result], path)
    stored = json.loads(path.read_text())[0]["outcomes"][0]["file"]
    assert stored == "trials/pump_bottle_100000_backbone.mcap"
    assert trial_path(path, stored) == recording
    assert trial_path(path, str(recording)) == recording  # an older file's absolute path
