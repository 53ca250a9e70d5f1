"""Bad evaluation JSON for ``vtb report`` and ``vtb diagnose`` (one typed loader) and trials
that count twice or are incomplete: each refused with one line naming the file, the entry and
the field; nothing written."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from recorder.record import record_episode
from study.analysis.result_loader import COST_FIELDS, load_result_entries
from teleop.config import TeleopConfig
from teleop.session import Episode
from tests.bad_input.refusal import assert_refused
from vtb.cli import main

OUTCOMES = [
    {"seed": 100000, "strict": True, "loose": True, "duration": 3.0, "file": "a.mcap"},
    {"seed": 100001, "strict": False, "loose": True, "duration": 9.0, "file": "b.mcap"},
]
ENTRY = {
    "task": "pump_bottle",
    "method": "backbone",
    "trials": 2,
    "n_strict": 1,
    "n_loose": 2,
    "outcomes": OUTCOMES,
}

WRONG = {
    "task": [123, "", None, "nope"],
    "method": [123, "", None, ["backbone"]],
    "trials": ["two", 2.5, True, None, 0, -1],
    "n_strict": ["one", 1.0, False, None, -1, 3],
    "n_loose": ["two", None, -2, 5],
    "outcomes": ["two", {"seed": 1}, [1, 2]],
    "unfinished": [True, {"trials_planned": 5}],
    "recipe": [1, ""],
    "cost": ["cheap", {"demo_seconds": "ten"}, {"demo_seconds": -1}, {"bribes": 1}],
}
"""Every field of an entry with values of the wrong type or out of range."""

WRONG_OUTCOME = {
    "seed": ["1", -1, None, 1.5],
    "strict": ["no", 0, None, "false"],
    "loose": ["yes", 1, None],
    "duration": ["long", -1.0],
    "file": [1, ""],
}


def _family() -> list:
    cases = [
        pytest.param({**ENTRY, k: v}, k, id=f"{k}={json.dumps(v)}")
        for k, vs in WRONG.items()
        for v in vs
    ]
    for k, vs in WRONG_OUTCOME.items():
        for v in vs:
            outcomes = [{**OUTCOMES[0], k: v}, OUTCOMES[1]]
            cases.append(pytest.param({**ENTRY, "outcomes": outcomes}, k, id=f"outcome.{k}={v!r}"))
    missing = [{k: v for k, v in ENTRY.items() if k != key} for key in ENTRY if key != "outcomes"]
    cases += [pytest.param(m, "", id=f"no-{set(ENTRY) - set(m)}") for m in missing]
    return cases


NAMED = {
    "strict-no": ({**ENTRY, "outcomes": [{**OUTCOMES[0], "strict": "no"}, OUTCOMES[1]]}, "strict"),
    "trials-str": ({**ENTRY, "trials": "two"}, "trials"),
    "method-int": ({**ENTRY, "method": 123}, "method"),
    "unfinished-true": ({**ENTRY, "unfinished": True}, "unfinished"),
    "strict-above-trials": ({**ENTRY, "n_strict": 3}, "n_strict"),
    "negative": ({**ENTRY, "n_loose": -1}, "n_loose"),
    "trials-0": ({k: v for k, v in {**ENTRY, "trials": 0}.items() if k != "outcomes"}, "trials"),
    "counts-disagree": ({**ENTRY, "n_strict": 2}, "n_strict"),
    "trials-disagree": ({**ENTRY, "trials": 1, "n_loose": 1, "n_strict": 1}, "trials"),
}


def _report(tmp_path: Path, *files: Path) -> list[str]:
    return ["report", *map(str, files), "--out", str(tmp_path / "out" / "t.md")]


@pytest.fixture
def out_dir(tmp_path: Path) -> Path:
    (tmp_path / "out").mkdir()
    return tmp_path


def _refused(capsys, tmp_path: Path, argv: list[str], names: str, inputs: list[Path]) -> str:
    line = assert_refused(capsys, argv, names, inputs, [tmp_path / "out" / "t.md"])
    assert not any((tmp_path / "out").iterdir()), "an output was left behind"
    return line


@pytest.mark.parametrize(("entry", "field"), _family())
def test_every_wrong_field_is_refused_naming_file_entry_and_field(
    entry, field, out_dir, capsys
) -> None:
    bad = out_dir / "bad.json"
    bad.write_text(json.dumps([ENTRY | {"method": "other"}, entry]))
    line = _refused(capsys, out_dir, _report(out_dir, bad), str(bad), [bad])
    assert "entry #2" in line and field in line, line


@pytest.mark.parametrize("name", NAMED)
def test_named_bad_entries_are_refused(name, out_dir, capsys) -> None:
    entry, field = NAMED[name]
    bad = out_dir / f"{name}.json"
    bad.write_text(json.dumps([entry]))
    line = _refused(capsys, out_dir, _report(out_dir, bad), str(bad), [bad])
    assert "entry #1" in line and field in line, line
    diag = ["diagnose", str(bad)]  # diagnose reads eval JSON through the same loader
    assert field in assert_refused(capsys, diag, str(bad), [bad], [])


def test_an_empty_list_is_refused(out_dir, capsys) -> None:
    bad = out_dir / "empty.json"
    bad.write_text("[]")
    assert "no entries" in _refused(capsys, out_dir, _report(out_dir, bad), str(bad), [bad])


def test_a_file_given_twice_is_one_trial_or_a_refusal(out_dir, capsys) -> None:
    good = out_dir / "good.json"
    good.write_text(json.dumps([ENTRY]))
    again = out_dir / "sub" / ".." / "good.json"
    (out_dir / "sub").mkdir()
    _refused(capsys, out_dir, _report(out_dir, good, again), "given twice", [good])
    copy = out_dir / "copy.json"  # a copy of the trials under another method name
    copy.write_text(json.dumps([{**ENTRY, "method": "renamed"}]))
    _refused(capsys, out_dir, _report(out_dir, good, copy), "a.mcap", [good, copy])


def test_optional_recipe_and_cost_and_relative_or_absolute_files_are_read(tmp_path) -> None:
    cost = dict.fromkeys(COST_FIELDS, 1.5)
    absolute = [{**OUTCOMES[0], "file": str(tmp_path / "a.mcap")}, OUTCOMES[1]]
    path = tmp_path / "r.json"
    path.write_text(
        json.dumps([{**ENTRY, "recipe": "demos-only", "cost": cost, "outcomes": absolute}])
    )
    (entry,) = load_result_entries([path])
    assert entry.recipe == "demos-only" and dict(entry.cost) == cost
    assert [entry.trial_path(o) for o in entry.outcomes] == [
        tmp_path / "a.mcap",
        tmp_path / "b.mcap",
    ]
    assert main(["report", str(path), "--out", str(tmp_path / "t.md")]) == 0
    assert "| demos-only | " in (tmp_path / "t.md").read_text()  # the recipes' table
    assert "1/2 (" in (tmp_path / "t.md").read_text()


@pytest.fixture(scope="module")
def trial(tmp_path_factory) -> Path:
    """One finished 1 s trial recording (no cameras), a cut copy and a ``.partial`` copy."""
    root = tmp_path_factory.mktemp("diag_inputs")
    path = root / "pump_bottle_000007.mcap"
    with Episode("pump_bottle", 7, TeleopConfig(max_duration=1.0), render=False) as ep:
        record_episode(ep, path)
    data = path.read_bytes()
    (root / "cut").mkdir()
    (root / "cut" / path.name).write_bytes(data[: len(data) * 3 // 4])
    (root / "partial").mkdir()
    (root / "partial" / f"{path.name}.partial").write_bytes(data[: len(data) // 2])
    return path


@pytest.mark.parametrize("which", ["cut", "partial"])
def test_diagnose_says_an_incomplete_trial_is_incomplete(trial, which, tmp_path, capsys) -> None:
    folder = trial.parent / which
    (path,) = list(folder.iterdir())
    out = tmp_path / "d.md"
    argv = ["diagnose", str(path), "--out", str(out)]
    line = assert_refused(capsys, argv, str(path), [folder], [out])
    assert "incomplete" in line and "under-force" not in line


def test_diagnose_counts_a_file_given_twice_once_and_refuses_a_copy(trial, tmp_path, capsys):
    out = tmp_path / "d.md"
    assert main(["diagnose", str(trial), str(trial), str(trial.parent), "--out", str(out)]) == 0
    per_trial = [line for line in out.read_text().splitlines() if trial.name in line]
    assert len(per_trial) == 1, per_trial
    copy = tmp_path / "recovered.mcap"
    shutil.copy(trial, copy)
    out2 = tmp_path / "d2.md"
    argv = ["diagnose", str(trial), str(copy), "--out", str(out2)]
    line = assert_refused(capsys, argv, str(copy), [trial, copy], [out2])
    assert "same trial" in line and str(trial) in line
