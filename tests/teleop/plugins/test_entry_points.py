"""The entry-point route for real: packages built and installed by ``uv pip`` into a temporary
environment, which then lists them, names the broken ones and checks the template's task.

The environment is a ``venv`` of this interpreter's base Python with a ``.pth`` that adds this
environment's site-packages (the studio and its libraries), so nothing is installed here and
nothing is downloaded: the packages build offline with setuptools, without build isolation.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

from teleop.taskdev.scaffold import write_task_package

ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "examples" / "vtb_touch_latch"

BROKEN_PYPROJECT = """\
[project]
name = "vtb-broken"
version = "0.1.0"

[project.entry-points."vtb.tasks"]
broken = "vtb_broken.task:Broken"
pump_bottle = "vtb_broken.task:Broken"

[build-system]
requires = ["setuptools>=61"]
build-backend = "setuptools.build_meta"

[tool.setuptools]
packages = ["vtb_broken"]
"""


def _uv() -> str:
    """A working uv: ``UV``, beside the base interpreter (``python -m pip install uv``) or on
    the path."""
    candidates = [
        os.environ.get("UV", ""),
        str(Path(sys.base_prefix) / "bin" / "uv"),
        shutil.which("uv") or "",
    ]
    for uv in candidates:
        if uv and Path(uv).exists():
            ok = subprocess.run([uv, "--version"], capture_output=True).returncode == 0
            if ok:
                return uv
    pytest.skip("no uv found to install packages with (set UV=/path/to/uv)")


def _environment(tmp_path: Path) -> Path:
    env = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env)], check=True)
    python = env / "bin" / "python"
    purelib = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    host = site.getsitepackages()[0]
    Path(purelib, "vtb_host.pth").write_text(f"import site; site.addsitedir({host!r})\n")
    return python


def _install(python: Path, *packages: Path) -> None:
    subprocess.run(
        [_uv(), "pip", "install", "--python", str(python), "--offline", "--no-deps"]
        + ["--no-build-isolation", "--no-cache", "--quiet", *map(str, packages)],
        check=True,
    )


def _vtb(python: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [python, "-m", "vtb.cli", *args], capture_output=True, text=True, env=env, cwd=python.parent
    )


def test_installed_tasks_are_listed_checked_and_broken_ones_named(tmp_path: Path) -> None:
    template = tmp_path / "button"
    write_task_package("button_press", template, [])
    broken = tmp_path / "broken"
    (broken / "vtb_broken").mkdir(parents=True)
    (broken / "pyproject.toml").write_text(BROKEN_PYPROJECT)
    (broken / "vtb_broken" / "__init__.py").write_text("")
    (broken / "vtb_broken" / "task.py").write_text("raise RuntimeError('half-written')\n")
    example = tmp_path / "example"  # setuptools writes build/ and egg-info beside the source
    shutil.copytree(EXAMPLE, example, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    python = _environment(tmp_path)
    _install(python, template, broken, example)

    listed = _vtb(python, "tasks")
    assert listed.returncode == 1
    out = listed.stdout.splitlines()
    assert [line.split(":")[0] for line in out] == [
        "button_press",
        "clean_whiteboard",
        "flip_rocker_switch",
        "insert_plug",
        "pump_bottle",
        "touch_latch",
    ]
    assert "[plugin vtb-button-press (vtb_button_press.task:ButtonPress)]" in out[0]
    assert "[built-in (teleop.tasks.pump_bottle:PumpBottle)]" in out[4]
    assert "[plugin vtb-touch-latch (vtb_touch_latch.task:TouchLatchBox)]" in out[5]
    err = listed.stderr.splitlines()
    assert len(err) == 2, listed.stderr
    assert "'broken' of vtb-broken" in err[0] and "RuntimeError: half-written" in err[0]
    assert "'pump_bottle' is declared twice" in err[1] and "vtb-broken" in err[1]

    checked = _vtb(python, "tasks", "check", "button_press", "--seeds", "5")
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "PASS variation-matters" in checked.stdout
    assert "button_press: passed" in checked.stdout

    refused = _vtb(python, "tasks", "check", "broken")
    assert refused.returncode == 2 and "half-written" in refused.stderr
