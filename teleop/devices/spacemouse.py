"""A 3Dconnexion SpaceMouse through pyspacemouse (hidapi): six axes, two buttons.

Left button: keep the episode and start the next; right button: discard it. Stopping is done
from the terminal (q or Esc is not on the SpaceMouse), or with Ctrl-C.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from teleop.devices.base import DeviceInput, DeviceUnavailableError, EpisodeEvent, InputDevice

INSTALL = "install it with: uv sync --extra devices (or pip install pyspacemouse hidapi)"
DEADBAND = 0.05
"""Readings below this magnitude are taken as rest."""


class SpaceMouseDevice(InputDevice):
    """Polls the SpaceMouse state; x forward, y left, z up as the puck moves."""

    name = "spacemouse"

    def __init__(self) -> None:
        try:
            import pyspacemouse
        except (ImportError, OSError) as exc:  # OSError: the hidapi shared library is missing
            raise DeviceUnavailableError(
                f"--device spacemouse needs pyspacemouse and hidapi ({exc}): {INSTALL}"
            ) from None
        self._lib: Any = pyspacemouse
        try:
            opened = pyspacemouse.open()
        except Exception as exc:  # the library raises its own types for absent devices
            opened, reason = None, str(exc)
        else:
            reason = "none found"
        if not opened:
            raise DeviceUnavailableError(
                f"--device spacemouse: no SpaceMouse found ({reason}); plug one in and allow "
                "access to its /dev/hidraw* (a udev rule for vendor 256f or 046d)"
            )
        self._device = opened
        self._buttons = [0, 0]

    def poll(self, t: float) -> DeviceInput:
        state = self._lib.read()
        velocity = np.array([state.y, -state.x, state.z, state.roll, state.pitch, -state.yaw])
        velocity[np.abs(velocity) < DEADBAND] = 0.0
        buttons = list(state.buttons[:2]) + [0] * (2 - len(state.buttons[:2]))
        events = []
        if buttons[0] and not self._buttons[0]:
            events.append(EpisodeEvent.KEEP)
        if buttons[1] and not self._buttons[1]:
            events.append(EpisodeEvent.DISCARD)
        self._buttons = buttons
        return DeviceInput(np.clip(velocity, -1.0, 1.0), 0.0, tuple(events))

    def close(self) -> None:
        if self._device is not None:
            self._lib.close()
            self._device = None

    def mapping(self) -> dict[str, str]:
        return {
            "puck": "translate: hand x/y/z; tilt and twist: rotate",
            "button 0": "keep",
            "button 1": "discard",
        }
