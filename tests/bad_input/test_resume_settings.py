"""``--resume`` means the same run: each stored setting changed on resume is refused, naming
the flag and both values; the run, its partial results and its recordings stay as they were."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from dataset.backbones.registry import make_backbone
from study.corrections.record_policy import SETTINGS_FILE, PolicyRecording
from study.evaluation.resume_settings import eval_settings
from teleop.config import CameraConfig
from tests.bad_input.refusal import assert_refused, snapshot
from vtb.cli import build_parser, main

TRAIN_CHANGES = [
    ("--lr", "0.1"),
    ("--seed", "5"),
    ("--contact-weight", "1.5"),
    ("--batch-size", "64"),
]


@pytest.mark.parametrize(("flag", "value"), TRAIN_CHANGES, ids=[c[0] for c in TRAIN_CHANGES])
def test_train_adapter_resume_refuses_each_changed_setting(fx, flag, value, tmp_path, capsys):
    run = tmp_path / "run"
    shutil.copytree(fx.run, run)
    argv = ["train-adapter", str(fx.res), "--out", str(run), "--quiet", "--resume"]
    line = assert_refused(capsys, [*argv, "--steps", "6", flag, value], flag, [run, fx.res], [])
    assert "--resume" in line and str(run) in line


def test_train_adapter_resume_with_the_same_flags_continues(fx, tmp_path, capsys) -> None:
    run = tmp_path / "run"
    shutil.copytree(fx.run, run)
    argv = ["train-adapter", str(fx.res), "--out", str(run), "--quiet", "--resume"]
    assert main([*argv, "--steps", "4", "--seed", "0", "--batch-size", "16"]) == 0


EVAL_BASE = [
    *("eval", "--task", "pump_bottle", "--backbone", "hold:50", "--trials", "2"),
    *("--seed", "100000", "--limit", "0.2"),
]
EVAL_CHANGES = {
    "--task": ["--task", "flip_rocker_switch"],
    "--backbone": ["--backbone", "hold:60"],
    "--seed": ["--seed", "100001"],
    "--limit": ["--limit", "0.3"],
    "--latency": ["--latency", "2"],
    "--method": ["--method", "renamed"],
    "--expert-at-contact": ["--expert-at-contact"],
}


def _replace(argv: list[str], change: list[str]) -> list[str]:
    out = list(argv)
    if change[0] in out:
        out[out.index(change[0]) + 1] = change[1]
    else:
        out += change
    return out


@pytest.fixture
def interrupted_eval(tmp_path) -> tuple[list[str], Path]:
    """The argv of an eval and the ``.json.partial`` its interruption left (one trial)."""
    out, json_path = tmp_path / "trials", tmp_path / "e.json"
    out.mkdir()
    argv = [*EVAL_BASE, "--out", str(out), "--json", str(json_path)]
    args = build_parser().parse_args(argv)
    settings = eval_settings(args, make_backbone("hold:50").id)
    trial = {"seed": 100000, "strict": False, "loose": False, "duration": 0.2, "file": "x"}
    entry = {"task": "pump_bottle", "method": "backbone", "trials": 1, "n_strict": 0}
    entry |= {"n_loose": 0, "outcomes": [trial]}
    entry["unfinished"] = {"trials_planned": 2, "settings": settings}
    partial = tmp_path / "e.json.partial"
    partial.write_text(json.dumps([entry]))
    (out / "pump_bottle_100000_backbone.mcap").write_bytes(b"a trial kept")
    return argv, partial


@pytest.mark.parametrize("flag", EVAL_CHANGES)
def test_eval_resume_refuses_each_changed_setting(interrupted_eval, flag, capsys) -> None:
    argv, partial = interrupted_eval
    changed = [*_replace(argv, EVAL_CHANGES[flag]), "--resume"]
    line = assert_refused(capsys, changed, flag, [partial, partial.parent / "trials"], [])
    assert str(partial) in line and partial.exists(), "the earlier results must stay"


def test_eval_resume_to_another_out_folder_is_refused(interrupted_eval, tmp_path, capsys):
    argv, partial = interrupted_eval
    other = tmp_path / "other"
    changed = [*_replace(argv, ["--out", str(other)]), "--resume"]
    assert_refused(capsys, changed, "--out", [partial], [other])


def _record_policy(out: Path, *extra: str) -> list[str]:
    return [
        *("record-policy", "--policy", "hold:50", "--episodes", "1", "--limit", "0.3"),
        *("--camera-size", "32x24", "--out", str(out), *extra),
    ]


RECORD_CHANGES = {
    "--task": ["--task", "flip_rocker_switch"],
    "--policy": ["--policy", "hold:60"],
    "--seed": ["--seed", "3"],
    "--limit": ["--limit", "0.5"],
    "--camera-size": ["--camera-size", "64x48"],
    "--correct": ["--correct"],
}


@pytest.fixture
def recorded(tmp_path) -> Path:
    """A record-policy folder as one episode under these settings left it."""
    out = tmp_path / "rp"
    out.mkdir()
    job = PolicyRecording(
        "pump_bottle", make_backbone("hold:50"), None, False, 0.3, CameraConfig(32, 24)
    )
    (out / SETTINGS_FILE).write_text(json.dumps({"settings": job.settings(0)}))
    (out / "pump_bottle_000000.mcap").write_bytes(b"an episode kept")
    return out


@pytest.mark.parametrize("flag", RECORD_CHANGES)
def test_record_policy_resume_refuses_each_changed_setting(recorded, flag, capsys) -> None:
    argv = _replace(_record_policy(recorded, "--resume"), RECORD_CHANGES[flag])
    assert_refused(capsys, argv, flag, [recorded], [])


def test_record_policy_resume_reruns_its_own_interrupted_episode(tmp_path, capsys) -> None:
    out = tmp_path / "rp"
    assert main(_record_policy(out)) == 0
    before = snapshot(out / "pump_bottle_000000.mcap")
    stale = out / "pump_bottle_000001.mcap.partial"
    stale.write_bytes(b"cut short")
    capsys.readouterr()
    assert main(_record_policy(out, "--episodes", "2", "--resume")) == 0
    assert "recorded again" in capsys.readouterr().out
    assert not stale.exists() and (out / "pump_bottle_000001.mcap").is_file()
    assert snapshot(out / "pump_bottle_000000.mcap") == before, "a kept episode changed"
