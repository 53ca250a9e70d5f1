"""A gamepad through pygame (SDL): sticks and buttons by a mapping file, rumble for the force.

Rumble: both motors at the reflected force's fraction of full scale (below 5% nothing, so a
resting hand feels no buzz), refreshed at most every 0.1 s; a click is a full-strength pulse of
``CLICK_PULSE`` s.
"""

from __future__ import annotations

import os
import sys
import time
import warnings
from collections.abc import Callable
from typing import IO, Any

from teleop.devices.base import DeviceInput, DeviceUnavailableError, InputDevice
from teleop.devices.gamepad_mapping import GamepadMapping, mapping_for

INSTALL = "install it with: uv sync --extra devices (or pip install pygame)"
RUMBLE_FLOOR = 0.05
"""Force fractions below this give no rumble."""
RUMBLE_PERIOD = 0.1
"""s between rumble updates (each lasts twice as long, so it never gaps)."""
CLICK_PULSE = 0.12
"""s of full-strength rumble when the latch or pump head clicks."""
HIGH_MOTOR_SHARE = 0.5
"""The high-frequency motor runs at this share of the low one (a softer buzz on top)."""


def rumble_amplitude(force_fraction: float) -> float:
    """Motor strength 0..1 for a reflected force of ``force_fraction`` of full scale."""
    if force_fraction < RUMBLE_FLOOR:
        return 0.0
    return min(force_fraction, 1.0)


def _pygame() -> Any:
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # the event pump needs video; no window
    os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        with warnings.catch_warnings():  # pygame 2.6 imports the deprecated pkg_resources
            warnings.simplefilter("ignore", UserWarning)
            import pygame
    except ImportError:
        raise DeviceUnavailableError(
            f"--device gamepad needs pygame, which is not installed: {INSTALL}"
        ) from None
    pygame.display.init()
    pygame.joystick.init()
    return pygame


class GamepadDevice(InputDevice):
    """The first joystick SDL finds (or ``index``), mapped by its mapping file."""

    name = "gamepad"

    def __init__(
        self,
        index: int = 0,
        mapping: GamepadMapping | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        pg = self._pg = _pygame()
        count = pg.joystick.get_count()
        if count <= index:
            raise DeviceUnavailableError(
                f"--device gamepad: no gamepad found (SDL sees {count}); plug one in "
                "(USB or paired Bluetooth) and check that /dev/input/js* or event* is readable"
            )
        self.joystick = pg.joystick.Joystick(index)
        self.joystick.init()
        self.controller = self.joystick.get_name()
        self.map = mapping or mapping_for(self.controller)
        self.clock = clock
        self._next_rumble = 0.0
        self._pulse_until = 0.0

    def poll(self, t: float) -> DeviceInput:
        pressed = [e.button for e in self._pg.event.get(self._pg.JOYBUTTONDOWN)]
        self._pg.event.pump()
        j = self.joystick
        axes = [j.get_axis(i) for i in range(j.get_numaxes())]
        held = {i for i in range(j.get_numbuttons()) if j.get_button(i)}
        return self.map.command(axes, held, pressed)

    def feedback(self, force_fraction: float, click: bool) -> None:
        now = self.clock()
        if click:
            self.joystick.rumble(1.0, 1.0, int(CLICK_PULSE * 1000))
            self._pulse_until = now + CLICK_PULSE
            return
        if now < self._pulse_until or now < self._next_rumble:
            return
        self._next_rumble = now + RUMBLE_PERIOD
        amplitude = rumble_amplitude(force_fraction)
        if amplitude == 0.0:
            self.joystick.stop_rumble()
        else:
            duration = int(2000 * RUMBLE_PERIOD)
            self.joystick.rumble(amplitude, HIGH_MOTOR_SHARE * amplitude, duration)

    def close(self) -> None:
        if self.joystick is not None:
            self.joystick.stop_rumble()
            self.joystick = None  # type: ignore[assignment]

    def mapping(self) -> dict[str, str]:
        return {"controller": self.controller, **self.map.describe()}


def calibrate(out: IO[str] = sys.stdout, seconds: float = 30.0, index: int = 0) -> None:
    """Print what each axis and button does as the person moves them, for ``seconds`` s."""
    pg = _pygame()
    if pg.joystick.get_count() <= index:
        raise DeviceUnavailableError(
            "--calibrate: no gamepad found; plug one in (USB or paired Bluetooth)"
        )
    j = pg.joystick.Joystick(index)
    j.init()
    mapping = mapping_for(j.get_name())
    print(
        f"{j.get_name()}: {j.get_numaxes()} axes, {j.get_numbuttons()} buttons, "
        f"{j.get_numhats()} hats; mapping {mapping.path.name} ({mapping.name})",
        file=out,
    )
    for key, action in mapping.describe().items():
        print(f"  {key}: {action}", file=out)
    print(f"move each stick and press each button ({seconds:g} s, Ctrl-C ends):", file=out)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for e in pg.event.get():
            if e.type == pg.JOYAXISMOTION and abs(e.value) > 0.5:
                target = mapping.axes.get(e.axis, ("nothing", 0.0))
                print(f"  axis {e.axis} = {e.value:+.2f} -> {target[0]}", file=out, flush=True)
            elif e.type == pg.JOYBUTTONDOWN:
                action = mapping.buttons.get(e.button, "nothing")
                print(f"  button {e.button} -> {action}", file=out, flush=True)
        time.sleep(0.02)
