"""Injected device input drives the hand, and the hand the leader and follower."""

from __future__ import annotations

import numpy as np

from teleop.config import TeleopConfig
from teleop.devices.base import EpisodeEvent
from teleop.devices.hand_drive import HandDriveConfig
from teleop.devices.person_session import run_person
from teleop.devices.sink import EpisodeSink
from tests.teleop.devices.fakes import ScriptedDevice


class Trace(EpisodeSink):
    def __init__(self) -> None:
        self.samples = []
        self.sources = []

    def begin(self, episode, source) -> None:
        self.sources.append(source)

    def sample(self, sample, inputs) -> None:
        self.samples.append(sample)

    def end(self, episode, keep) -> None:
        pass


def _drive(velocity, at=1.0):
    device = ScriptedDevice([EpisodeEvent.STOP], at=at, velocity=velocity)
    trace = Trace()
    report = run_person(
        "pump_bottle", 0, device, TeleopConfig(max_duration=3.0), [trace], render=False
    )
    return trace, report


def test_the_tool_moves_the_way_the_input_says():
    speed = HandDriveConfig().max_speed
    trace, report = _drive((1.0, 0.0, -1.0, 0.0, 0.0, 0.0))
    first, last = trace.samples[0].pose_executed.position, trace.samples[-1].pose_executed.position
    moved = last - first
    assert report.episodes[0].event is EpisodeEvent.STOP
    assert moved[0] > 0.5 * speed and moved[2] < -0.5 * speed  # about max_speed for 1 s
    assert abs(moved[1]) < 0.2 * speed
    leader = trace.samples[-1].leader
    assert leader is not None and np.any(leader.hand_wrench != 0.0)


def test_still_input_holds_the_tool():
    trace, _ = _drive((0.0,) * 6, at=0.5)
    first, last = trace.samples[0].pose_executed.position, trace.samples[-1].pose_executed.position
    assert np.linalg.norm(last - first) < 5e-3


def test_driving_into_the_table_trips_the_reflex_not_the_session():
    device = ScriptedDevice([EpisodeEvent.STOP], at=14.0, velocity=(0.0, 0.0, -1.0, 0, 0, 0))
    config = TeleopConfig(max_duration=15.0)
    report = run_person("pump_bottle", 0, device, config, [], render=False)
    result = report.episodes[0].result
    assert result.reflex is not None, f"peak {result.peak_force:.1f} N"
    assert report.episodes[0].event is EpisodeEvent.STOP  # the person still ends the episode
