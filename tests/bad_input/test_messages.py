"""Messages name the user's flags: choice lists show the values a user types, a refusal
offers only flags its command has, an interrupted eval's refusal says ``--resume`` exists, and
an export append tells another recording under a known id from the same one."""

from __future__ import annotations

import argparse
import json
import shutil
from enum import Enum

import pytest

from core.errors import ConfigError
from core.run.run_status import refuse_unfinished, write_status
from dataset.export import export
from teleop.disturbance.spec import parse_disturb
from tests.bad_input.refusal import assert_refused
from tests.fixtures_data import UNTIL_CONTACT
from tests.recorder.helpers import record_short
from vtb.cli import build_parser, main


def _actions(parser: argparse.ArgumentParser, where: str = "vtb"):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _actions(sub, f"{where} {name}")
        else:
            yield where, action


def test_no_choice_list_holds_enum_members() -> None:
    found = [
        (where, action.dest)
        for where, action in _actions(build_parser())
        if action.choices is not None and any(isinstance(c, Enum) for c in action.choices)
    ]
    assert not found, f"argparse would print these choices as enum reprs: {found}"


@pytest.mark.parametrize(
    "argv",
    [
        ["recipe", "--task", "pump_bottle", "--out", "x", "--methods", "nope"],
        ["benchmark", "--out", "x", "--methods", "backbone", "nope"],
    ],
    ids=["recipe", "benchmark"],
)
def test_an_unknown_method_lists_the_values(argv, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert "'nope'" in err and "one of: backbone, vt-bridge" in err
    assert "<MethodName" not in err


def test_an_unfinished_run_is_offered_only_the_flags_the_command_has(tmp_path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.json").write_text(json.dumps({"train": {}}))
    write_status(run, 0, 10)
    with pytest.raises(ConfigError) as offered:
        refuse_unfinished(run, "--adapter")
    with pytest.raises(ConfigError) as not_offered:
        refuse_unfinished(run, "--init", allow_flag=False)
    assert "--allow-unfinished" in str(offered.value)
    assert "--allow-unfinished" not in str(not_offered.value)
    for exc in (offered, not_offered):
        assert f"--resume --out {run}" in str(exc.value) and "of 10 steps" in str(exc.value)


def test_an_interrupted_eval_says_resume_exists(tmp_path, capsys) -> None:
    json_path = tmp_path / "eval.json"
    partial = tmp_path / "eval.json.partial"
    partial.write_text("{}")
    argv = ["eval", "--task", "pump_bottle", "--backbone", "scripted", "--trials", "1"]
    argv += ["--json", str(json_path), "--out", str(tmp_path / "trials")]
    line = assert_refused(capsys, argv, str(partial), [partial], [json_path, tmp_path / "trials"])
    assert "--resume" in line


def test_an_append_tells_another_recording_under_a_known_id(recordings, tmp_path) -> None:
    plain = recordings / "pump_bottle_000001.mcap"
    again = tmp_path / "again" / plain.name  # the same recording, elsewhere
    again.parent.mkdir()
    shutil.copyfile(plain, again)
    disturbed = tmp_path / "disturbed" / plain.name  # seed 1 again, disturbed: the same id
    disturbed.parent.mkdir()
    record_short(disturbed, seed=1, config=UNTIL_CONTACT, disturb=parse_disturb("approach:0.015"))
    root = tmp_path / "ds"
    kw = {"include_incomplete": True, "progress": False}
    export([plain], root, log=lambda line: None, **kw)
    said: list[str] = []
    export([again], root, log=said.append, quiet=True, **kw)
    assert not said  # the same content: a routine skip, not printed when quiet
    export([disturbed], root, log=said.append, quiet=True, **kw)
    assert len(said) == 1, said
    assert "pump_bottle_000001" in said[0] and "another recording" in said[0]
    assert str(disturbed) in said[0]
