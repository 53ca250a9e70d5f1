"""A person's episodes on disk: keep, discard (nothing left), stop, and replay."""

from __future__ import annotations

import json

import numpy as np

from recorder.person_recording import RecordingSink
from recorder.reader import read_episode
from recorder.verify import verify_file
from teleop.config import TeleopConfig
from teleop.devices.base import DeviceInput, EpisodeEvent
from teleop.devices.person_session import run_person
from teleop.devices.replay import RecordedInput, ReplayDevice, TimedInput, load_recording
from tests.teleop.devices.fakes import ScriptedDevice

CONFIG = TeleopConfig(max_duration=2.0)


def test_events_keep_discard_and_stop_and_a_discard_leaves_nothing(tmp_path):
    device = ScriptedDevice([EpisodeEvent.DISCARD, EpisodeEvent.KEEP, EpisodeEvent.STOP], at=0.3)
    sink = RecordingSink(tmp_path)
    report = run_person("pump_bottle", 7, device, CONFIG, [sink], render=False)
    assert [e.event for e in report.episodes] == [
        EpisodeEvent.DISCARD,
        EpisodeEvent.KEEP,
        EpisodeEvent.STOP,
    ]
    assert [e.result.seed for e in report.episodes] == [7, 7, 8]  # a discard redoes its seed
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "pump_bottle_000007.mcap",
        "pump_bottle_000008.mcap",
    ]
    for path in sink.kept:
        assert verify_file(path).ok
        header = read_episode(path, images=False).header
        assert header is not None and header.operator["device"] == "scripted"
        assert isinstance(json.loads(header.operator["mapping"]), dict)


def test_a_recorded_input_replayed_gives_the_same_episode(tmp_path):
    records = (
        TimedInput(0.0, DeviceInput(np.array([0.3, 0.0, -1.0, 0.0, 0.2, 0.0]))),
        TimedInput(0.8, DeviceInput(np.array([0.0, -0.5, 0.0, 0.0, 0.0, 0.4]), 0.5)),
        TimedInput(1.5, DeviceInput(np.zeros(6), 0.0, (EpisodeEvent.KEEP,))),
    )
    first = tmp_path / "first"
    run_person(
        "pump_bottle",
        3,
        ReplayDevice(RecordedInput(records)),
        CONFIG,
        [RecordingSink(first)],
        render=False,
    )
    original = first / "pump_bottle_000003.mcap"
    recorded = load_recording(original)
    assert recorded.seed == 3 and recorded.task == "pump_bottle"
    again = tmp_path / "again"
    run_person(
        "pump_bottle", 3, ReplayDevice(recorded), CONFIG, [RecordingSink(again)], render=False
    )
    a = read_episode(original, images=False)
    b = read_episode(again / "pump_bottle_000003.mcap", images=False)
    assert len(a) == len(b) > 30
    assert np.array_equal(a.q, b.q) and np.array_equal(a.wrench_ext, b.wrench_ext)
    assert np.array_equal(a.q_des, b.q_des)
