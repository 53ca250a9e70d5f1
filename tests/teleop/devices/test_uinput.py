"""Input injected through the kernel (python-evdev's UInput) where /dev/uinput exists: a
virtual gamepad's stick, read back by pygame (SDL), moves the command."""

from __future__ import annotations

import os
import time

import pytest


def test_a_virtual_gamepad_moves_the_command():
    if not os.path.exists("/dev/uinput") or not os.access("/dev/uinput", os.W_OK):
        pytest.skip("no writable /dev/uinput on this machine (containers usually have none)")
    evdev = pytest.importorskip("evdev", reason="python-evdev: uv sync --extra devices")
    pytest.importorskip("pygame")
    from evdev import AbsInfo, UInput, ecodes

    from teleop.devices.gamepad import GamepadDevice
    from teleop.devices.gamepad_mapping import mapping_for

    stick = AbsInfo(value=0, min=-32768, max=32767, fuzz=0, flat=0, resolution=0)
    caps = {
        ecodes.EV_ABS: [(ecodes.ABS_X, stick), (ecodes.ABS_Y, stick)],
        ecodes.EV_KEY: [ecodes.BTN_SOUTH, ecodes.BTN_EAST, ecodes.BTN_START],
    }
    with UInput(caps, name="vtb virtual pad", vendor=0x1234, product=0x5678) as pad:
        time.sleep(0.5)  # udev creates the device node
        device = GamepadDevice(mapping=mapping_for("generic"))
        try:
            pad.write(ecodes.EV_ABS, ecodes.ABS_Y, -32768)  # stick forward
            pad.syn()
            time.sleep(0.2)
            assert device.poll(0.0).velocity[0] == pytest.approx(1.0, abs=0.01)
        finally:
            device.close()
    assert evdev is not None
