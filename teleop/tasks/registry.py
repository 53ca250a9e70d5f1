"""The task registry: the built-in tasks, the tasks installed packages declare, and references.

Explicit, with no import side effects: the built-ins are listed here by module and class, and
installed packages declare theirs as entry points of the group ``vtb.tasks`` (``name =
"package.module:Class"``), read once when the registry is first used. A task's module loads at
its first ``create``, so the names alone (help texts, refusing an unknown name) import nothing
heavy and ``vtb --help`` starts fast. ``package.module:Class`` in place of a name loads a task
that is not installed.

A broken entry (a duplicated name, a plugin whose module raises, a class that is not a task)
does not stop the others: it is kept as a :class:`TaskProblem`, listed by ``vtb tasks``, and
creating it raises the one-line :class:`PluginError`.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from enum import StrEnum
from importlib.metadata import entry_points
from typing import TYPE_CHECKING

from core.errors import PluginError, UnknownNameError

if TYPE_CHECKING:
    from teleop.tasks.base import Task

ENTRY_POINT_GROUP = "vtb.tasks"
"""The entry-point group an installed package declares its tasks in."""
REFERENCES_ENV = "VTB_TASK_REFERENCES"
"""``NAME=package.module:Class`` pairs, ``;``-separated: tasks loaded by reference. Loading a
reference adds its pair here, so the worker processes a command starts (which inherit the
environment) find the task by the name its recordings carry."""

_BUILTINS = (
    ("pump_bottle", "PumpBottle"),
    ("clean_whiteboard", "CleanWhiteboard"),
    ("insert_plug", "InsertPlug"),
    ("flip_rocker_switch", "FlipRockerSwitch"),
)
"""(task name, which is also its module under ``teleop.tasks``; the Task class there, whose
``name`` is that name)."""


class Origin(StrEnum):
    """Where a task comes from."""

    BUILTIN = "built-in"
    PLUGIN = "plugin"
    REFERENCE = "reference"


@dataclass(frozen=True)
class TaskSource:
    """A registered task's origin: ``target`` is its ``module:Class``; ``package`` the
    distribution that declares it (plugins only)."""

    origin: Origin
    target: str
    package: str = ""

    def describe(self) -> str:
        if self.origin is Origin.PLUGIN:
            return f"plugin {self.package} ({self.target})"
        return f"{self.origin} ({self.target})"


@dataclass(frozen=True)
class TaskProblem:
    """An entry that could not be registered or loaded: who declared it and what is wrong."""

    name: str
    package: str
    message: str


@dataclass(frozen=True)
class _Entry:
    source: TaskSource
    factory: Callable[[], Task]


class TaskRegistry:
    """Task names to factories, with where each comes from; ``create`` also takes a
    ``module:Class`` reference (see :mod:`teleop.tasks.interface`)."""

    kind = "task"

    def __init__(self, group: str = ENTRY_POINT_GROUP) -> None:
        self._group = group
        self._entries: dict[str, _Entry] | None = None
        self._problems: dict[str, TaskProblem] = {}
        """Broken names: creating one raises its message."""

    def _built(self) -> dict[str, _Entry]:
        if self._entries is None:
            self._entries = {}
            for name, class_name in _BUILTINS:
                target = f"teleop.tasks.{name}:{class_name}"
                self._entries[name] = _Entry(
                    TaskSource(Origin.BUILTIN, target), _loader(name, target, "")
                )
            self._add_plugins()
        return self._entries

    def _all(self) -> dict[str, _Entry]:
        """The registered entries, and the references named in the environment now (read at
        every lookup: the variable is this process's, and its children's, to change)."""
        built = self._built()
        found = {
            name: _Entry(TaskSource(Origin.REFERENCE, target), _reference_loader(name, target))
            for name, target in _environment_references().items()
            if name not in built
        }
        return {**found, **built}

    def _add_plugins(self) -> None:
        assert self._entries is not None
        claims: dict[str, list[tuple[str, str]]] = {}
        for ep in entry_points(group=self._group):
            package = ep.dist.name if ep.dist is not None else "(unknown package)"
            claims.setdefault(ep.name, []).append((package, ep.value))
        for name, found in sorted(claims.items()):
            package, target = found[0]
            if name in self._entries or len(found) > 1:
                owners = (
                    [self._entries[name].source.describe()] if name in self._entries else []
                ) + [f"plugin {p} ({t})" for p, t in found]
                message = f"task {name!r} is declared twice: by {' and by '.join(owners)}"
                self._problems[name] = TaskProblem(name, ", ".join(p for p, _ in found), message)
                if name not in self._entries:  # a built-in keeps its name; two plugins lose it
                    self._entries[name] = _Entry(
                        TaskSource(Origin.PLUGIN, target, package), _refuse(message)
                    )
                continue
            self._entries[name] = _Entry(
                TaskSource(Origin.PLUGIN, target, package), _loader(name, target, package)
            )

    def problems(self) -> list[TaskProblem]:
        """The declared entries that are broken so far (loading a task may add one)."""
        self._built()
        return sorted(self._problems.values(), key=lambda p: p.name)

    def source(self, name: str) -> TaskSource:
        if _is_reference(name):
            return TaskSource(Origin.REFERENCE, name)
        return self._entry(name).source

    def _entry(self, name: str) -> _Entry:
        entries = self._all()
        try:
            return entries[name]
        except KeyError:
            raise UnknownNameError(self.kind, name, entries) from None

    def create(self, name: str) -> Task:
        """A fresh task by registered name or ``module:Class`` reference."""
        if _is_reference(name):
            return _create_reference(name, self)
        entry = self._entry(name)
        try:
            return entry.factory()
        except PluginError as exc:
            if entry.source.origin is Origin.PLUGIN:
                self._problems[name] = TaskProblem(name, entry.source.package, str(exc))
            raise

    def require(self, name: str) -> str:
        """``name`` if it names a task, else the error listing the options. A registered name
        builds nothing; a reference is loaded and checked (that is the only way to know)."""
        if _is_reference(name):
            _create_reference(name, self)
        else:
            self._entry(name)
        return name

    def names(self) -> list[str]:
        return sorted(self._all())

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._all()

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())


def _is_reference(name: str) -> bool:
    return ":" in name


def _loader(name: str, target: str, package: str) -> Callable[[], Task]:
    """A factory that imports ``target`` when first called and checks it is the task ``name``."""

    def create() -> Task:
        from teleop.tasks.interface import describe_error, instantiate, require_task_class

        where = f"{name!r} of {package} ({target})" if package else f"{name!r} ({target})"
        module, _, attr = target.partition(":")
        try:
            obj = getattr(importlib.import_module(module), attr)
        except Exception as exc:  # a plugin's own bug: any exception, said in one line
            raise PluginError(f"task {where}: loading failed: {describe_error(exc)}") from exc
        cls = require_task_class(obj, where)
        if cls.name != name:
            raise PluginError(f"task {where}: the class is named {cls.name!r}, not {name!r}")
        return instantiate(cls, where)

    return create


def _reference_loader(name: str, target: str) -> Callable[[], Task]:
    """A factory for a reference the environment names: its class must carry ``name``."""

    def create() -> Task:
        from teleop.tasks.interface import instantiate, load_reference, require_task_class

        cls = require_task_class(load_reference(target), repr(target))
        if cls.name != name:
            raise PluginError(
                f"task {name!r} ({REFERENCES_ENV}: {target}): the class is named {cls.name!r}"
            )
        return instantiate(cls, repr(target))

    return create


def _refuse(message: str) -> Callable[[], Task]:
    def create() -> Task:
        raise PluginError(message)

    return create


def _environment_references() -> dict[str, str]:
    pairs = (p.partition("=") for p in os.environ.get(REFERENCES_ENV, "").split(";"))
    return {name: target for name, _, target in pairs if name and target}


def _create_reference(reference: str, registry: TaskRegistry) -> Task:
    """Load ``module:Class``; its name must not be another registered task's."""
    from teleop.tasks.interface import instantiate, load_reference, require_task_class

    cls = require_task_class(load_reference(reference), repr(reference))
    entries = registry._all()
    if cls.name in entries:
        other = entries[cls.name].source
        if other.target != reference:
            raise PluginError(
                f"task {cls.name!r} ({reference}): the name is already registered by "
                f"{other.describe()}"
            )
    else:
        # Its recordings carry the name: later lookups here and in the worker processes this
        # one starts (they inherit the environment) find the same class.
        known = os.environ.get(REFERENCES_ENV, "")
        os.environ[REFERENCES_ENV] = ";".join(filter(None, (known, f"{cls.name}={reference}")))
    return instantiate(cls, repr(reference))


TASKS = TaskRegistry()
DEFAULT_TASK = "pump_bottle"
