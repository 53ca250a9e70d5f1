"""Stamping: wall-clock start + simulation time in every log time and header, sim time kept."""

import datetime as dt
import json
import time

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from core.errors import ConfigError
from recorder.clock import recording_start_ns
from recorder.reader import read_episode

from .helpers import record_short


def test_log_times_are_the_wall_clock_start_plus_simulation_time(tmp_path, monkeypatch) -> None:
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    before = time.time_ns()
    path = tmp_path / "pump_bottle_000004.mcap"
    samples = record_short(path, seed=4)
    ep = read_episode(path, images=False)
    start = ep.header.start_time_ns
    assert before - 1_000_000_000 < start <= time.time_ns() and start % 1_000_000_000 == 0
    assert dt.datetime.fromtimestamp(start / 1e9, dt.UTC).year >= 2025  # a real date
    assert np.array_equal(ep.time, [round(s.time * 1e9) / 1e9 for s in samples])
    expected = {start + round(s.time * 1e9) for s in samples}
    factory = DecoderFactory()
    sim_times = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            assert message.log_time in expected and message.publish_time == message.log_time
            if channel.message_encoding == "json":
                progress = json.loads(message.data)
                sim_times.append(progress["sim_time"])
                assert start + round(progress["sim_time"] * 1e9) == message.log_time
                continue
            decoded = factory.decoder_for(channel.message_encoding, schema)(message.data)
            for headed in getattr(decoded, "transforms", [decoded]):  # TFMessage: each one
                if hasattr(headed, "header"):  # all but the robot description's String
                    stamp = headed.header.stamp
                    assert stamp.sec * 10**9 + stamp.nanosec == message.log_time, channel.topic
        starts = {m.name: m.metadata["start_time_ns"] for m in reader.iter_metadata()}
    assert starts == {"episode_start": str(start), "episode": str(start)}
    assert np.allclose(sim_times, ep.time, atol=1e-9)


def test_source_date_epoch_fixes_the_start_and_the_bytes(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    a, b = tmp_path / "a" / "pump_bottle_000005.mcap", tmp_path / "b" / "pump_bottle_000005.mcap"
    for path in (a, b):
        path.parent.mkdir()
        record_short(path, seed=5)
    assert read_episode(a, images=False).header.start_time_ns == 1_700_000_000 * 10**9
    assert a.read_bytes() == b.read_bytes()
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "yesterday")
    with pytest.raises(ConfigError, match="SOURCE_DATE_EPOCH"):
        recording_start_ns()
