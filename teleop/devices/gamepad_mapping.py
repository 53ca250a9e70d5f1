"""Gamepad mapping files: which axis and button of a controller does what.

One JSON file per controller family in ``teleop/devices/mappings/``; the first whose ``match``
strings occur in the controller's SDL name is used, else ``generic.json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import InputFileError
from teleop.devices.base import DeviceInput, EpisodeEvent

MAPPINGS = Path(__file__).with_name("mappings")
AXIS_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
TARGETS = (*AXIS_NAMES, "grip")
"""What an analog axis may drive."""
DEADBAND = 0.12
"""Stick readings below this magnitude are taken as rest (sticks never centre exactly)."""


@dataclass(frozen=True)
class GamepadMapping:
    """Axis index -> (target, scale); button index -> an event or a target with a sign."""

    name: str
    match: tuple[str, ...]
    axes: dict[int, tuple[str, float]]
    buttons: dict[int, str]
    """``keep``/``discard``/``stop``, or ``vz+``-style: a target at full command while held."""
    trigger_rest: dict[int, float]
    """Axes that rest at this value (triggers rest at -1): mapped from rest..1 to 0..1."""
    path: Path

    @staticmethod
    def load(path: Path) -> GamepadMapping:
        try:
            data = json.loads(path.read_text())
            axes = {int(k): (str(v[0]), float(v[1])) for k, v in data["axes"].items()}
            buttons = {int(k): str(v) for k, v in data["buttons"].items()}
            rest = {int(k): float(v) for k, v in data.get("trigger_rest", {}).items()}
            mapping = GamepadMapping(data["name"], tuple(data["match"]), axes, buttons, rest, path)
        except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
            raise InputFileError(path, f"not a gamepad mapping ({exc})") from None
        events = {e.value for e in EpisodeEvent}
        for target, _ in axes.values():
            if target not in TARGETS:
                raise InputFileError(path, f"axis target {target!r}, allowed: {', '.join(TARGETS)}")
        for action in buttons.values():
            if action not in events and action.rstrip("+-") not in TARGETS:
                allowed = ", ".join([*sorted(events), "vz+", "vz-", "..."])
                raise InputFileError(path, f"button action {action!r}, allowed: {allowed}")
        return mapping

    def describe(self) -> dict[str, str]:
        """What each input does, for the episode metadata and ``--calibrate``."""
        out = {f"axis {i}": f"{t} x{s:g}" for i, (t, s) in sorted(self.axes.items())}
        out.update({f"button {i}": a for i, a in sorted(self.buttons.items())})
        out["mapping"] = self.path.name
        return out

    def command(self, axes: list[float], held: set[int], pressed: list[int]) -> DeviceInput:
        """The command from axis readings (-1..1), the buttons held and those pressed since
        the last poll (in order)."""
        velocity = np.zeros(6)
        grip = 0.0
        for i, (target, scale) in self.axes.items():
            if i >= len(axes):
                continue
            value = axes[i]
            if i in self.trigger_rest:
                rest = self.trigger_rest[i]
                value = (value - rest) / (1.0 - rest)
            if abs(value) < DEADBAND:
                continue
            value *= scale
            if target == "grip":
                grip = max(grip, min(max(value, 0.0), 1.0))
            else:
                k = AXIS_NAMES.index(target)
                velocity[k] = min(max(velocity[k] + value, -1.0), 1.0)
        for i in held:
            action = self.buttons.get(i, "")
            if action[:-1] in AXIS_NAMES and action[-1] in "+-":
                velocity[AXIS_NAMES.index(action[:-1])] = 1.0 if action[-1] == "+" else -1.0
            elif action.rstrip("+") == "grip":
                grip = 1.0
        events = tuple(
            EpisodeEvent(self.buttons[i])
            for i in pressed
            if self.buttons.get(i) in {e.value for e in EpisodeEvent}
        )
        return DeviceInput(velocity, grip, events)


def mapping_for(controller_name: str, folder: Path = MAPPINGS) -> GamepadMapping:
    """The mapping whose ``match`` strings occur in ``controller_name`` (case-insensitive)."""
    name = controller_name.lower()
    for path in sorted(folder.glob("*.json")):
        if path.name == "generic.json":
            continue
        mapping = GamepadMapping.load(path)
        if any(m.lower() in name for m in mapping.match):
            return mapping
    return GamepadMapping.load(folder / "generic.json")
