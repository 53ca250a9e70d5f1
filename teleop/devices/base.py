"""The one small interface every input device implements, and what a poll returns."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from core.errors import VtbError


class EpisodeEvent(StrEnum):
    """What a person asks of the episode, as ``lerobot-record`` does it."""

    KEEP = "keep"
    """Keep this episode and start the next one."""
    DISCARD = "discard"
    """Throw this episode away and record the same seed again."""
    STOP = "stop"
    """Keep this episode and stop."""


@dataclass(frozen=True)
class DeviceInput:
    """One poll of a device."""

    velocity: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """(6,) hand velocity command [vx, vy, vz, wx, wy, wz], each in -1..1 of the device's
    full scale (the hand drive turns it into m/s and rad/s), base frame."""
    grip: float = 0.0
    """0..1, how hard the person presses the grip (0: the plan's gripper opening held)."""
    events: tuple[EpisodeEvent, ...] = ()
    """Episode events since the last poll, in order."""

    def to_record(self) -> dict:
        """Plain JSON data (the ``/operator/device`` payload)."""
        return {
            "velocity": [float(v) for v in self.velocity],
            "grip": float(self.grip),
            "events": [e.value for e in self.events],
        }

    @staticmethod
    def from_record(data: dict) -> DeviceInput:
        return DeviceInput(
            np.asarray(data["velocity"], dtype=float),
            float(data["grip"]),
            tuple(EpisodeEvent(e) for e in data.get("events", ())),
        )


class DeviceUnavailableError(VtbError):
    """A device library is missing or the device is not plugged in: the message says which,
    and what to install or plug in."""


class InputDevice(ABC):
    """Polled by the person's hand drive at its update rate (100 Hz of simulated time)."""

    name: str = "device"
    """Kind of device, recorded as the episode's ``operator``."""

    @abstractmethod
    def poll(self, t: float) -> DeviceInput:
        """The command now; ``t`` is the episode's simulated time, s."""

    @abstractmethod
    def close(self) -> None:
        """Release the device (restore the terminal, stop rumble); safe to call twice."""

    def feedback(self, force_fraction: float, click: bool) -> None:
        """Render the reflected force where the device can: ``force_fraction`` 0..1 of full
        scale; ``click`` True once when the latch or pump head gives way. Default: nothing."""
        return None

    @property
    def exhausted(self) -> bool:
        """True when the device has no more input to give (a replay that has been played)."""
        return False

    def mapping(self) -> dict[str, str]:
        """What each input does, recorded as the episode's mapping."""
        return {}

    def __enter__(self) -> InputDevice:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
