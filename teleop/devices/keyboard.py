"""The terminal keyboard, read in cbreak mode: works over SSH and with no X server.

A terminal reports key-down and key-repeat, never key-up. So a key sets its axis to full
command, which holds while the key repeats and decays once it stops: the first press holds
long enough to bridge the terminal's repeat delay (250-600 ms), a repeating key only a little
longer than the repeat period, so letting go stops the hand within about 0.2 s.
"""

from __future__ import annotations

import math
import os
import select
import sys
import termios
import time
import tty
from collections.abc import Callable

import numpy as np

from teleop.devices.base import DeviceInput, DeviceUnavailableError, EpisodeEvent, InputDevice
from teleop.devices.keymap import ESCAPES, KEYS, key_map_text

FIRST_HOLD = 0.65
"""s the command holds after a first press (longer than the usual repeat delay)."""
REPEAT_HOLD = 0.09
"""s the command holds after a repeat (longer than the usual 30-40 ms repeat period)."""
DECAY = 0.06
"""s, time constant of the decay once the hold is over."""
FINE = 0.2
"""Shift with a movement key (its capital letter) moves at this fraction of full speed."""
REPEATING = 0.12
"""s: a press this soon after the last one of the same key is a repeat."""


def parse_keys(text: str) -> list[str]:
    """Key names in ``text``: printable characters as themselves, arrows and Esc by name."""
    keys: list[str] = []
    i = 0
    while i < len(text):
        if text[i] == "\x1b":
            seq = next((s for s in ESCAPES if text.startswith(s, i)), None)
            if seq is not None:
                keys.append(ESCAPES[seq])
                i += len(seq)
                continue
            if text.startswith("\x1b[", i):  # another CSI sequence (F-keys): skip it whole
                j = i + 2
                while j < len(text) and not text[j].isalpha() and text[j] != "~":
                    j += 1
                i = j + 1
                continue
            keys.append("esc")
            i += 1
            continue
        keys.append(text[i])
        i += 1
    return keys


class _Axis:
    """One key-driven command: full while its key repeats, decaying after."""

    def __init__(self) -> None:
        self.sign = 0.0
        self.last = -math.inf
        self.hold = FIRST_HOLD

    def press(self, sign: float, now: float) -> None:
        """``sign`` carries the level too: a fine (Shift) key presses at ``FINE`` of full."""
        repeat = sign == self.sign and now - self.last < REPEATING
        self.hold = REPEAT_HOLD if repeat else FIRST_HOLD
        self.sign, self.last = sign, now

    def value(self, now: float) -> float:
        late = now - self.last - self.hold
        if late <= 0.0:
            return self.sign
        level = math.exp(-late / DECAY)
        return self.sign * level if level > 0.01 else 0.0


class KeyboardDevice(InputDevice):
    """Reads key presses from ``fd`` (default: standard input), without blocking.

    ``clock`` (s, monotonic) is injectable so the decay is tested without waiting.
    """

    name = "keyboard"

    def __init__(self, fd: int | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.fd = sys.stdin.fileno() if fd is None else fd
        self.clock = clock
        self._saved: list | None = None
        if os.isatty(self.fd):
            self._saved = termios.tcgetattr(self.fd)
            tty.setcbreak(self.fd)  # keys one by one, no echo; Ctrl-C still interrupts
        elif fd is None:
            raise DeviceUnavailableError(
                "--device keyboard reads the terminal: standard input is not one "
                "(run it in a terminal, over SSH or in tmux)"
            )
        self._axes = [_Axis() for _ in range(6)]
        self._grip = _Axis()
        self._pending = ""

    def _read(self) -> str:
        chunks = []
        while select.select([self.fd], [], [], 0.0)[0]:
            data = os.read(self.fd, 1024)
            if not data:
                break
            chunks.append(data.decode("utf-8", errors="ignore"))
        return "".join(chunks)

    def poll(self, t: float) -> DeviceInput:
        now = self.clock()
        events: list[EpisodeEvent] = []
        for key in parse_keys(self._read()):
            action = KEYS.get(key.lower() if len(key) == 1 else key)
            if action is None:
                continue
            level = FINE if len(key) == 1 and key.isupper() else 1.0
            if action.event is not None:
                events.append(action.event)
            elif action.grip:
                self._grip.press(1.0, now)
            elif action.axis is not None:
                self._axes[action.axis].press(level * action.sign, now)
        velocity = np.array([a.value(now) for a in self._axes])
        return DeviceInput(velocity, max(self._grip.value(now), 0.0), tuple(events))

    def close(self) -> None:
        if self._saved is not None:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._saved = None

    def mapping(self) -> dict[str, str]:
        return {key: action.label for key, action in KEYS.items()}

    @staticmethod
    def help_text() -> str:
        return key_map_text()
