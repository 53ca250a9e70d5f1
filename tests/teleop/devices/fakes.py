"""Injected device input for tests: scripted per episode (fakes live here, not in teleop)."""

from __future__ import annotations

import numpy as np

from teleop.devices.base import DeviceInput, EpisodeEvent, InputDevice


class ScriptedDevice(InputDevice):
    """Episode k moves the hand with ``velocity`` until ``at`` s, then sends ``events[k]``."""

    name = "scripted"

    def __init__(self, events: list[EpisodeEvent], at: float, velocity=(0, 0, 0, 0, 0, 0)):
        self.events = events
        self.at = at
        self.velocity = np.asarray(velocity, dtype=float)
        self.episode = -1
        self._sent = True
        self.feedback_calls: list[tuple[float, bool]] = []
        self.closed = False

    def poll(self, t: float) -> DeviceInput:
        if t == 0.0:
            self.episode += 1
            self._sent = False
        if t >= self.at and not self._sent:
            self._sent = True
            return DeviceInput(np.zeros(6), 0.0, (self.events[self.episode],))
        return DeviceInput(self.velocity if t < self.at else np.zeros(6))

    def feedback(self, force_fraction: float, click: bool) -> None:
        self.feedback_calls.append((force_fraction, click))

    def close(self) -> None:
        self.closed = True

    @property
    def exhausted(self) -> bool:
        return self.episode + 1 >= len(self.events) and self._sent
