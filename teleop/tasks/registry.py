"""The task registry: explicit, with every task added here by name."""

from __future__ import annotations

from teleop.registry import Registry
from teleop.tasks.base import Task
from teleop.tasks.clean_whiteboard import CleanWhiteboard
from teleop.tasks.flip_rocker_switch import FlipRockerSwitch
from teleop.tasks.insert_plug import InsertPlug
from teleop.tasks.pump_bottle import PumpBottle


def _build() -> Registry[Task]:
    registry: Registry[Task] = Registry("task")
    for cls in (PumpBottle, CleanWhiteboard, InsertPlug, FlipRockerSwitch):
        registry.register(cls.name, cls)
    return registry


TASKS: Registry[Task] = _build()
DEFAULT_TASK = "pump_bottle"
