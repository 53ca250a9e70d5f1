"""The task registry: explicit, with every task added here by name.

Each entry names a task module and its class; the module (MuJoCo, pinocchio, the scene) loads
at the first ``create`` of that task, so the names alone (help texts, refusing an unknown
name) import nothing heavy and ``vtb --help`` starts fast.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING

from teleop.registry import Registry

if TYPE_CHECKING:
    from teleop.tasks.base import Task

_ENTRIES = (
    ("pump_bottle", "PumpBottle"),
    ("clean_whiteboard", "CleanWhiteboard"),
    ("insert_plug", "InsertPlug"),
    ("flip_rocker_switch", "FlipRockerSwitch"),
)
"""(task name, which is also its module under ``teleop.tasks``; the Task class there, whose
``name`` is that name)."""


def _loader(module: str, class_name: str) -> Callable[[], Task]:
    """A factory that imports ``teleop.tasks.MODULE`` when first called."""

    def create() -> Task:
        return getattr(importlib.import_module(f"teleop.tasks.{module}"), class_name)()

    return create


def _build() -> Registry[Task]:
    registry: Registry[Task] = Registry("task")
    for name, class_name in _ENTRIES:
        registry.register(name, _loader(name, class_name))
    return registry


TASKS: Registry[Task] = _build()
DEFAULT_TASK = "pump_bottle"
