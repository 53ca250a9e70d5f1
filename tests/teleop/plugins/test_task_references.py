"""``--task package.module:Class`` and the task interface: bad input is one line naming the
task and what is wrong, with a non-zero exit."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from core.errors import PluginError
from teleop.tasks.registry import REFERENCES_ENV, TASKS, Origin, TaskRegistry
from vtb.cli import main

FAKES = "tests.teleop.plugins.fakes"
ROOT = Path(__file__).resolve().parents[3]


def test_a_reference_loads_the_class_and_its_name_then_resolves(monkeypatch) -> None:
    tasks = TaskRegistry()
    task = tasks.create(f"{FAKES}:WeakOperator")
    assert task.name == "weak_operator"
    assert tasks.source(f"{FAKES}:WeakOperator").origin is Origin.REFERENCE
    # its recordings carry the name: in this process the name finds the same class
    assert type(tasks.create("weak_operator")) is type(task)
    assert tasks.require(f"{FAKES}:WeakOperator") == f"{FAKES}:WeakOperator"
    # and in a worker process this one starts (it inherits the environment)
    probe = "from teleop.tasks.registry import TASKS; print(TASKS.create('weak_operator').name)"
    worker = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, check=True
    )
    assert worker.stdout.strip() == "weak_operator"
    assert "weak_operator" in TASKS  # the environment names it to every registry
    monkeypatch.setenv(REFERENCES_ENV, "")
    assert "weak_operator" not in TASKS


@pytest.mark.parametrize(
    ("reference", "expected"),
    [
        (f"{FAKES}:not_a_task", "not a Task subclass (a function)"),
        (f"{FAKES}:NoPlan", "'no_plan' (" + f"'{FAKES}:NoPlan'): missing method(s) plan"),
        (f"{FAKES}:NoTool", "'no_tool' (" + f"'{FAKES}:NoTool'): class attribute 'tool' must"),
        (f"{FAKES}:NoInstruction", "class attribute 'instruction' is missing"),
        (f"{FAKES}:TakenName", "'pump_bottle' (" + f"{FAKES}:TakenName): the name is already"),
        (f"{FAKES}:Missing", f"module {FAKES} has no 'Missing'"),
        ("tests.teleop.plugins.raising_plugin:Task", "RuntimeError: the plugin's own bug"),
        ("nosuch_module_xyz:Task", "ModuleNotFoundError"),
        (":Task", "a reference looks like package.module:Class"),
    ],
)
def test_a_bad_reference_is_one_line_naming_it(reference: str, expected: str) -> None:
    with pytest.raises(PluginError) as info:
        TaskRegistry().create(reference)
    message = str(info.value)
    assert expected in message and "\n" not in message
    assert reference.split(":")[-1] in message


def test_the_command_line_refuses_a_bad_reference_before_any_episode(capsys) -> None:
    assert main(["tasks", "check", f"{FAKES}:NoPlan"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no_plan" in err[0] and "missing method(s) plan" in err[0]
    assert main(["teleop", "--task", f"{FAKES}:not_a_task"]) == 2
    assert "not a Task subclass" in capsys.readouterr().err


def test_a_built_in_is_also_reachable_by_its_reference() -> None:
    assert TaskRegistry().create("teleop.tasks.pump_bottle:PumpBottle").name == "pump_bottle"
    assert TASKS.source("pump_bottle").origin is Origin.BUILTIN


def test_a_failed_check_names_the_property_and_the_seed_and_exits_1(capsys) -> None:
    assert main(["tasks", "check", f"{FAKES}:WeakOperator", "--seeds", "1"]) == 1
    captured = capsys.readouterr()
    assert "FAIL operator-succeeds seed 200000: strict on 0/1 seeds (needs 1)" in captured.out
    assert "1 task(s) failed the check" in captured.err
