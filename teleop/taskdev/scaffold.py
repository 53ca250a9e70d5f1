"""``vtb tasks new``: write a small installable package holding a new task.

The files are the templates in ``teleop/taskdev/template/`` (package data), filled in with
:class:`string.Template`: the task module with the four methods, a test that runs the
conformance check, a README and a ``pyproject.toml`` declaring the ``vtb.tasks`` entry point.
"""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from string import Template

from core.errors import ConfigError, OutputWriteError, require_output
from core.partial import partial_path

NEW_NAME = re.compile(r"[a-z][a-z0-9_]*")
"""A new task's name: it is also part of its Python package's name."""

FILES = (
    ("pyproject.toml.in", "pyproject.toml"),
    ("README.md.in", "README.md"),
    ("init.py.in", "{module}/__init__.py"),
    ("task.py.in", "{module}/task.py"),
    ("test_task.py.in", "tests/test_task.py"),
)
"""(template, where it goes in the package)."""


@dataclass(frozen=True)
class NewTask:
    """The names a new task's package is written with."""

    name: str
    """The task's registered name, ``button_press``."""

    @property
    def module(self) -> str:
        return f"vtb_{self.name}"

    @property
    def dist(self) -> str:
        return f"vtb-{self.name.replace('_', '-')}"

    @property
    def class_name(self) -> str:
        return "".join(part.capitalize() for part in self.name.split("_") if part)

    @property
    def title(self) -> str:
        return self.name.replace("_", " ").capitalize()


def write_task_package(name: str, out: Path, taken: list[str]) -> list[Path]:
    """Write the package for task ``name`` into the new folder ``out``; ``taken`` are the
    registered names. Returns the files written (relative to ``out``)."""
    if not NEW_NAME.fullmatch(name):
        raise ConfigError(
            f"task name {name!r}: use lower-case letters, digits and _, starting with a letter"
        )
    if name in taken:
        raise ConfigError(f"task name {name!r} is already registered; taken: {', '.join(taken)}")
    require_output("--out", out)
    new = NewTask(name)
    values = {
        "name": new.name,
        "module": new.module,
        "dist": new.dist,
        "class_name": new.class_name,
        "title": new.title,
    }
    templates = files("teleop.taskdev") / "template"
    building = partial_path(out)
    if building.exists():
        shutil.rmtree(building)
    written = []
    try:
        for template, target in FILES:
            text = Template(templates.joinpath(template).read_text()).substitute(values)
            path = Path(target.format(module=new.module))
            (building / path).parent.mkdir(parents=True, exist_ok=True)
            (building / path).write_text(text)
            written.append(path)
        building.rename(out)
    except OSError as exc:
        shutil.rmtree(building, ignore_errors=True)
        raise OutputWriteError.of(out, exc) from exc
    return written
