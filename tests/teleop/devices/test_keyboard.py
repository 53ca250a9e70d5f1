"""The keyboard device on a pipe, with an injected clock: keys, repeats, decay and events."""

from __future__ import annotations

import os

import pytest

from teleop.devices.base import EpisodeEvent
from teleop.devices.keyboard import FIRST_HOLD, REPEAT_HOLD, KeyboardDevice, parse_keys
from teleop.devices.keymap import KEYS, key_map_text


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def keyboard():
    read, write = os.pipe()
    clock = Clock()
    device = KeyboardDevice(fd=read, clock=clock)
    yield device, write, clock
    device.close()
    os.close(read)
    os.close(write)


def test_escape_sequences_and_plain_keys_parse():
    assert parse_keys("x\x1b[C\x1b[Dq\x1b") == ["x", "right", "left", "q", "esc"]
    assert parse_keys("\x1bOA\x1b[15~n") == ["up", "n"]  # an F-key is skipped whole


def test_a_key_commands_full_rate_that_decays_after_it_stops_repeating(keyboard):
    device, write, clock = keyboard
    os.write(write, b"x")
    assert device.poll(0.0).velocity[2] == -1.0
    clock.now += FIRST_HOLD * 0.9  # the terminal's repeat delay: still held
    assert device.poll(0.0).velocity[2] == -1.0
    for _ in range(5):  # repeating every 30 ms
        clock.now += 0.03
        os.write(write, b"x")
        assert device.poll(0.0).velocity[2] == -1.0
    clock.now += REPEAT_HOLD + 0.02
    decaying = device.poll(0.0).velocity[2]
    assert -1.0 < decaying < 0.0
    clock.now += 0.5
    assert device.poll(0.0).velocity[2] == 0.0


def test_episode_keys_become_events_in_order(keyboard):
    device, write, _ = keyboard
    os.write(write, b"\x1b[D\x1b[Cnrq")
    polled = device.poll(0.0)
    assert polled.events == (
        EpisodeEvent.DISCARD,
        EpisodeEvent.KEEP,
        EpisodeEvent.KEEP,
        EpisodeEvent.DISCARD,
        EpisodeEvent.STOP,
    )
    assert not device.poll(0.0).events  # each event once


def test_key_map_lists_every_key():
    text = key_map_text()
    for key in KEYS:
        assert key in text
