"""What a loaded class must have to be a task, and loading a ``package.module:Class`` reference.

Each check fails with one :class:`PluginError` line that names the task (or the reference, while
no name is known yet) and what is wrong. The module of a reference is imported here, so this is
called only when a task is created or listed, never when the registry is built.
"""

from __future__ import annotations

import importlib
import inspect
import os
import sys

from core.errors import PLAIN_NAME, PluginError
from teleop.robot.panda_model import ToolSpec
from teleop.tasks.base import Task

REFERENCE_SEPARATOR = ":"
"""``package.module:Class``: a task named by where its class is."""


def describe_error(exc: BaseException) -> str:
    """An exception as one line: its type and its first line."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def load_reference(reference: str) -> object:
    """The object ``module:attr`` names. The current folder is put on the import path first
    (as uvicorn and gunicorn do), so a task file that is not installed can be named from the
    folder that holds it."""
    module_name, _, attr = reference.partition(REFERENCE_SEPARATOR)
    if not module_name or not attr or REFERENCE_SEPARATOR in attr:
        raise PluginError(f"task {reference!r}: a reference looks like package.module:Class")
    cwd = os.getcwd()
    if cwd not in sys.path:
        sys.path.append(cwd)
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # a plugin's own bug: any exception, said in one line
        raise PluginError(
            f"task {reference!r}: importing {module_name} failed: {describe_error(exc)}"
        ) from exc
    try:
        return getattr(module, attr)
    except AttributeError:
        raise PluginError(f"task {reference!r}: module {module_name} has no {attr!r}") from None


def require_task_class(obj: object, where: str) -> type[Task]:
    """``obj`` as a concrete Task subclass with its class attributes; ``where`` says where it
    came from (a reference, an entry point) for the message."""
    if not (inspect.isclass(obj) and issubclass(obj, Task)):
        kind = type(obj).__name__ if not inspect.isclass(obj) else f"class {obj.__name__}"
        raise PluginError(
            f"task {where}: not a Task subclass (a {kind}); subclass teleop.tasks.api.Task"
        )
    label = _label(obj, where)
    missing = sorted(getattr(obj, "__abstractmethods__", ()))
    if missing:
        raise PluginError(
            f"task {label}: missing method(s) {', '.join(missing)} "
            "(a task implements sample, build, monitor and plan)"
        )
    for attr, kind in (("name", str), ("instruction", str), ("tool", ToolSpec)):
        if not hasattr(obj, attr):
            raise PluginError(
                f"task {label}: class attribute {attr!r} is missing "
                "(a task sets name, instruction and tool)"
            )
        value = getattr(obj, attr)
        if not isinstance(value, kind):
            raise PluginError(
                f"task {label}: class attribute {attr!r} must be a "
                f"{kind.__name__}, got {type(value).__name__}"
            )
    for attr in ("cue_monotone", "hidden_defeats_replay"):
        if not isinstance(getattr(obj, attr), bool):
            raise PluginError(
                f"task {label}: class attribute {attr!r} must be True or False, "
                f"got {getattr(obj, attr)!r}"
            )
    if obj.required_force is not None and not isinstance(obj.required_force, str):
        raise PluginError(
            f"task {label}: class attribute 'required_force' must be the name of a hidden "
            f"parameter or None, got {obj.required_force!r}"
        )
    if not PLAIN_NAME.fullmatch(obj.name):
        raise PluginError(
            f"task {label}: name {obj.name!r} is not a plain name (letters, "
            "digits and _ . + -, starting with a letter or digit)"
        )
    if not obj.instruction.strip():
        raise PluginError(f"task {label}: the instruction is empty")
    return obj


def _label(cls: type, where: str) -> str:
    name = getattr(cls, "name", None)
    return f"{name!r} ({where})" if isinstance(name, str) else where


def instantiate(cls: type[Task], where: str) -> Task:
    """``cls()``, a constructor's failure said in one line."""
    try:
        return cls()
    except Exception as exc:  # a plugin's own bug
        raise PluginError(
            f"task {_label(cls, where)}: creating it failed: {describe_error(exc)}"
        ) from exc
