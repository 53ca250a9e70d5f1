"""``vtb diagnose``: trial causes from real recordings, the classifier, and the task rules."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from core.errors import UnknownNameError
from recorder.reader import read_episode
from recorder.record import record_episode
from study.analysis.diagnose import Cause, classify
from study.analysis.diagnose_rules import RULES, rule_for
from study.analysis.trial_features import TrialFeatures
from teleop.config import TeleopConfig
from teleop.session import Episode
from teleop.tasks.registry import TASKS
from vtb.cli import main


def _demo(path: Path, seed: int, limit: float) -> Path:
    """A scripted-operator pump episode, no cameras, ended at strict success or ``limit`` s."""
    with Episode("pump_bottle", seed, TeleopConfig(max_duration=limit), render=False) as ep:
        record_episode(ep, path, stop_when_strict=True)
    return path


@pytest.fixture(scope="module")
def trials(tmp_path_factory) -> Path:
    """Three real recordings: a full demo (success, about 9 s of simulation), one cut at 5.5 s
    just after the head is touched (under-force), and a 1 s hold-backbone trial (timeout)."""
    root = tmp_path_factory.mktemp("diag")
    demos = root / "demos"
    demos.mkdir()
    _demo(demos / "pump_bottle_000005.mcap", 5, 30.0)
    _demo(demos / "pump_bottle_000006.mcap", 6, 5.5)
    args = ["eval", "--task", "pump_bottle", "--backbone", "hold:50", "--trials", "1"]
    args += ["--seed", "100000", "--limit", "1.0", "--out", str(root / "eval")]
    assert main([*args, "--json", str(root / "eval.json")]) == 0
    return root


def _per_trial(text: str) -> dict[str, list[str]]:
    rows = text.split("### Per trial")[1].splitlines()
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows if r.startswith("| ")]
    return {c[0]: c for c in cells[2:]}  # by file name, past the header and separator rows


def test_diagnose_classifies_real_trials(trials, capsys) -> None:
    out = trials / "diagnosis.md"
    assert main(["diagnose", str(trials / "demos"), str(trials / "eval"), "--out", str(out)]) == 0
    text = out.read_text()
    assert text in capsys.readouterr().out
    rows = _per_trial(text)
    assert len(rows) == 3
    success, cut = rows["pump_bottle_000005.mcap"], rows["pump_bottle_000006.mcap"]
    (hold,) = (r for name, r in rows.items() if name.endswith("_backbone.mcap"))
    assert success[1:4] == ["teleop", "pump_bottle", "success"]
    assert success[4] == "yes"  # a success engaged its object
    assert float(success[8]) > float(success[5]) > 0  # success comes after contact
    at_contact, at_peak = map(float, success[6].split(" / "))
    assert max(at_contact, at_peak) < 100 * rule_for("pump_bottle").tolerance
    assert cut[3] == "under-force" and cut[8] == "-"
    peak, required = map(float, cut[7].split(" / "))
    assert peak < required
    assert hold[1:4] == ["backbone", "pump_bottle", "timeout"] and hold[5] == "-"
    assert hold[4] == "no" and hold[6] == "- / -"  # never touched, never pushed
    assert hold[9] == "-" and 0 < float(success[9]) < 10  # mm a frame while pressing
    assert "| teleop | pump_bottle | 2 | 1 | 0 | 1 | 0 | 0 | 0 |" in text
    assert "| backbone | pump_bottle | 0 | - | - |" in text  # never in contact: no jitter
    assert "| backbone | pump_bottle | 1 | 0 | 0 | 0 | 0 | 1 | 0 |" in text
    assert "hidden" in text  # it says where the requirement came from
    hidden = read_episode(trials / "demos" / "pump_bottle_000006.mcap", images=False).header
    assert required == pytest.approx(hidden.hidden["full_force"], abs=0.05)


def test_diagnose_refuses_before_reading(trials, tmp_path, capsys) -> None:
    out = tmp_path / "d.md"
    out.write_text("keep")
    missing = tmp_path / "nope.mcap"
    assert main(["diagnose", str(missing), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "already exists" in err[0] and out.read_text() == "keep"
    assert main(["diagnose", str(missing)]) == 2
    assert "nope.mcap" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["diagnose", str(empty)]) == 2
    assert "no trial recordings" in capsys.readouterr().err


TOUCHED = TrialFeatures(
    onset=4.0,
    position_error=0.005,
    peak_position_error=0.005,
    jitter=0.001,
    engaged=False,
    peak_force=30.0,
    requirement=40.0,
    time_to_success=None,
    reflex=False,
    timed_out=True,
)


@pytest.mark.parametrize(
    ("change", "cause"),
    [
        (dict(time_to_success=9.0, peak_force=41.0), Cause.SUCCESS),
        (dict(position_error=0.05), Cause.MISSED),
        (dict(peak_position_error=0.05), Cause.MISSED),  # slid off before its hardest push
        (dict(position_error=0.05, engaged=True), Cause.UNDER_FORCE),  # landed off, slid in
        (dict(), Cause.UNDER_FORCE),
        (dict(reflex=True, peak_force=95.0), Cause.OVER_FORCE),
        (dict(reflex=True, position_error=0.05), Cause.OVER_FORCE),  # stopped by the reflex
        (dict(peak_force=85.0), Cause.OVER_FORCE),  # over twice the requirement
        (dict(onset=None, position_error=None, peak_force=0.0), Cause.TIMEOUT),
        (dict(peak_force=45.0), Cause.TIMEOUT),  # on target, enough force, not done in time
        (dict(onset=None, position_error=None, peak_force=0.0, timed_out=False), Cause.OTHER),
        (dict(peak_force=45.0, timed_out=False), Cause.OTHER),
    ],
)
def test_classifier_covers_every_cause(change: dict, cause: Cause) -> None:
    assert classify(replace(TOUCHED, **change), rule_for("pump_bottle")) == cause


def test_tolerance_decides_missed_per_task() -> None:
    plug, board = rule_for("insert_plug"), rule_for("clean_whiteboard")
    off = replace(TOUCHED, position_error=0.02)  # 2 cm: outside the socket, on the board
    assert classify(off, plug) == Cause.MISSED and classify(off, board) == Cause.UNDER_FORCE


def test_every_task_has_a_rule_that_matches_its_scene() -> None:
    assert set(RULES.names()) == set(TASKS.names())
    for name in TASKS.names():
        rule = rule_for(name)
        variation = TASKS.create(name).sample(np.random.default_rng(0))
        assert rule.requirement in variation.hidden and set(rule.target) <= set(variation.visible)
        assert rule.tolerance > 0 and rule.over_force_ratio > 1
    with Episode("pump_bottle", 0, render=False) as ep:
        assert rule_for("pump_bottle").tolerance == ep.model.geom("pump_head").size[0]
    with Episode("insert_plug", 0, render=False) as ep:
        wall = ep.model.geom("socket_wall_0")
        gap = wall.pos[0] - wall.size[0] - ep.model.geom("tool_plug").size[0]
        assert rule_for("insert_plug").tolerance == pytest.approx(gap)
    with pytest.raises(UnknownNameError, match="pump_bottle"):
        rule_for("pump_botle")
