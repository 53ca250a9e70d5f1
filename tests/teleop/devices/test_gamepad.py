"""Gamepad mappings, rumble, and pygame's answer when no gamepad is plugged in."""

from __future__ import annotations

import pytest

from teleop.devices.base import DeviceUnavailableError, EpisodeEvent
from teleop.devices.gamepad import RUMBLE_FLOOR, GamepadDevice, rumble_amplitude
from teleop.devices.gamepad_mapping import MAPPINGS, GamepadMapping, mapping_for


def test_every_mapping_file_loads_and_names_its_inputs():
    for path in MAPPINGS.glob("*.json"):
        mapping = GamepadMapping.load(path)
        assert mapping.describe()["mapping"] == path.name


def test_controllers_find_their_mapping():
    assert mapping_for("Xbox Wireless Controller").path.name == "xbox.json"
    assert mapping_for("DualSense Wireless Controller").path.name == "dualsense.json"
    assert mapping_for("Some Pad").path.name == "generic.json"


def test_sticks_and_buttons_make_the_command():
    xbox = mapping_for("Xbox")
    axes = [0.0, -1.0, -1.0, 0.05, 0.5, 1.0]  # stick forward, right stick down, trigger in
    command = xbox.command(axes, held=set(), pressed=[0])
    assert command.velocity[0] == 1.0  # forward is +x
    assert command.velocity[2] == -0.5  # right stick down (+0.5) is -z
    assert command.velocity[5] == 0.0  # inside the deadband
    assert command.grip == 1.0
    assert command.events == (EpisodeEvent.KEEP,)
    assert xbox.command([0.0] * 6, held={4}, pressed=[]).velocity[2] == 1.0  # LB: up


def test_rumble_follows_the_force_above_a_floor():
    assert rumble_amplitude(RUMBLE_FLOOR / 2) == 0.0
    assert rumble_amplitude(0.5) == 0.5
    assert rumble_amplitude(3.0) == 1.0


def test_no_gamepad_plugged_in_is_one_line_saying_so():
    pytest.importorskip("pygame")
    with pytest.raises(DeviceUnavailableError, match="plug one in"):
        GamepadDevice(index=8)  # SDL counts the pads; none has index 8 here
