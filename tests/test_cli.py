"""The ``vtb`` command: help everywhere, one clear line and a non-zero exit on bad input."""

import subprocess
import sys

import pytest

from vtb.cli import build_parser, main


def test_every_subcommand_has_help(capsys: pytest.CaptureFixture[str]) -> None:
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    expected = {"demo", "tasks", "teleop", "record", "verify", "recover", "view", "plot"}
    assert expected <= set(commands)
    for name in commands:
        with pytest.raises(SystemExit) as info:
            main([name, "--help"])
        assert info.value.code == 0
        assert "usage" in capsys.readouterr().out


def test_unknown_task_is_one_clear_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["teleop", "--task", "pump_botle"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown task 'pump_botle'" in err[0] and "pump_bottle" in err[0]


def test_bad_camera_size(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["teleop", "--camera-size", "big"]) == 2
    assert "224x224" in capsys.readouterr().err


def test_demo_refuses_an_existing_output(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--out", str(tmp_path)]) == 2
    assert "already exists" in capsys.readouterr().err


def test_console_script_lists_tasks() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "vtb.cli", "tasks"], capture_output=True, text=True, check=True
    ).stdout
    assert "insert_plug" in out and "flip_rocker_switch" in out
