"""``--device`` values: which device a spec names, checked before any work, and opening it."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from core.errors import ConfigError
from teleop.devices.base import InputDevice


class DeviceKind(StrEnum):
    KEYBOARD = "keyboard"
    GAMEPAD = "gamepad"
    SPACEMOUSE = "spacemouse"
    REPLAY = "replay"


SPEC_HELP = "keyboard, gamepad, spacemouse, or replay:FILE (a person's .mcap or an event file)"


@dataclass(frozen=True)
class DeviceSpec:
    kind: DeviceKind
    path: Path | None = None
    """The recording or event file of ``replay:``."""

    @staticmethod
    def parse(text: str, flag: str = "--device") -> DeviceSpec:
        kind, _, rest = text.partition(":")
        if kind not in {k.value for k in DeviceKind}:
            raise ConfigError(f"{flag} {text!r}: allowed: {SPEC_HELP}")
        if DeviceKind(kind) is DeviceKind.REPLAY:
            if not rest:
                raise ConfigError(f"{flag} replay needs a file: replay:FILE.mcap")
            path = Path(rest)
            if not path.is_file():
                raise ConfigError(f"{flag} {text}: {path} is not a file")
            return DeviceSpec(DeviceKind.REPLAY, path)
        if rest:
            raise ConfigError(f"{flag} {text!r}: only replay takes a file; allowed: {SPEC_HELP}")
        return DeviceSpec(DeviceKind(kind))

    def open(self) -> InputDevice:
        """Open the device; a missing library or an unplugged device raises
        :class:`~teleop.devices.base.DeviceUnavailableError`."""
        if self.kind is DeviceKind.KEYBOARD:
            from teleop.devices.keyboard import KeyboardDevice

            return KeyboardDevice()
        if self.kind is DeviceKind.GAMEPAD:
            from teleop.devices.gamepad import GamepadDevice

            return GamepadDevice()
        if self.kind is DeviceKind.SPACEMOUSE:
            from teleop.devices.spacemouse import SpaceMouseDevice

            return SpaceMouseDevice()
        from teleop.devices.replay import ReplayDevice, load_input

        assert self.path is not None
        return ReplayDevice(load_input(self.path))
