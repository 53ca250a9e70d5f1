"""``vtb tasks new``: the package it writes, and what it refuses before writing anything."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

from vtb.cli import main


def test_new_writes_an_installable_package(tmp_path: Path, capsys) -> None:
    out = tmp_path / "lamp"
    assert main(["tasks", "new", "press_lamp", "--out", str(out)]) == 0
    assert "wrote 5 files" in capsys.readouterr().out
    project = tomllib.loads((out / "pyproject.toml").read_text())
    assert project["project"]["name"] == "vtb-press-lamp"
    entry = project["project"]["entry-points"]["vtb.tasks"]
    assert entry == {"press_lamp": "vtb_press_lamp.task:PressLamp"}
    task = ast.parse((out / "vtb_press_lamp" / "task.py").read_text())
    (cls,) = [n for n in task.body if isinstance(n, ast.ClassDef) and n.name == "PressLamp"]
    methods = {n.name: ast.get_docstring(n) for n in cls.body if isinstance(n, ast.FunctionDef)}
    assert set(methods) == {"sample", "build", "monitor", "plan"} and all(methods.values())
    ast.parse((out / "tests" / "test_task.py").read_text())
    assert not list(tmp_path.glob("*.partial"))


def test_new_refuses_bad_names_and_existing_folders(tmp_path: Path, capsys) -> None:
    assert main(["tasks", "new", "Bad-Name", "--out", str(tmp_path / "a")]) == 2
    assert "lower-case letters" in capsys.readouterr().err
    assert main(["tasks", "new", "pump_bottle", "--out", str(tmp_path / "b")]) == 2
    assert "already registered" in capsys.readouterr().err
    assert main(["tasks", "new", "lamp", "--out", str(tmp_path)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert main(["tasks", "new", "lamp"]) == 2
    assert "--out" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []
