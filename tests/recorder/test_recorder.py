"""Recorder: round trip, truncation and recovery, SIGKILL, verify, determinism, plain readers."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from core.errors import InputFileError, OutputExistsError
from recorder.reader import read_episode
from recorder.record import targets
from recorder.recover import recover
from recorder.ros2_types import SHARED_CONTROL_TOPICS, TOPICS, Topic
from recorder.verify import verify_file
from recorder.writer import EpisodeWriter, partial_path

from .helpers import keep_all, record_short, rewrite

START_S = 1_750_000_000
"""SOURCE_DATE_EPOCH of the shared recording: 2025-06-15 15:06:40 UTC."""


def _sim_ns(message) -> int:
    """ns of simulation time of a message in the shared recording."""
    return message.log_time - START_S * 1_000_000_000


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> tuple[Path, list]:
    path = tmp_path_factory.mktemp("rec") / "pump_bottle_000000.mcap"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", str(START_S))
        samples = record_short(path)
    return path, samples


def test_round_trip_values_are_equal(recorded) -> None:
    path, samples = recorded
    ep = read_episode(path)
    assert ep.complete and ep.outcome is not None and not partial_path(path).exists()
    assert len(ep) == len(samples)
    assert np.array_equal(ep.time, [round(s.time * 1e9) / 1e9 for s in samples])
    assert np.array_equal(ep.q, [s.q for s in samples])
    assert np.array_equal(ep.tau, [s.tau for s in samples])
    assert np.array_equal(ep.q_des, [s.q_des for s in samples])
    assert np.array_equal(ep.wrench_ext, [s.wrench_ext for s in samples])
    assert np.array_equal(ep.tau_ext, [s.tau_ext for s in samples])
    assert np.array_equal(ep.contact_wrench, [s.contact_wrench for s in samples])
    assert np.array_equal(ep.pose_desired[:, :3], [s.pose_desired.position for s in samples])
    assert np.array_equal(ep.pose_executed[:, 3:], [s.pose_executed.quaternion for s in samples])
    assert np.array_equal(ep.feedback_torque, [s.leader.feedback_torque for s in samples])
    assert ep.phase == [s.phase for s in samples]
    assert len(ep.images["left"]) == len(samples) and ep.images["wrist"][0][:2] == b"\xff\xd8"
    assert ep.header.task == "pump_bottle" and ep.header.hidden.keys() == {
        "full_force",
        "preload",
        "height_offset",
    }


def test_output_that_exists_is_refused(recorded) -> None:
    path, _ = recorded
    with pytest.raises(OutputExistsError):
        EpisodeWriter(path, read_episode(path, images=False).header)


def test_a_set_resumes_past_finished_episodes_but_not_partial_ones(tmp_path) -> None:
    pairs = targets(tmp_path, "pump_bottle", 10, 3)
    pairs[0][1].touch()
    with pytest.raises(OutputExistsError):
        targets(tmp_path, "pump_bottle", 10, 3)
    assert targets(tmp_path, "pump_bottle", 10, 3, skip_finished=True) == pairs[1:]
    partial_path(pairs[1][1]).touch()
    with pytest.raises(OutputExistsError, match="partial"):
        targets(tmp_path, "pump_bottle", 10, 3, skip_finished=True)


@pytest.mark.parametrize("fraction", [0.5, 0.7, 0.9])
def test_truncated_file_gives_the_complete_prefix_and_recovers(recorded, tmp_path, fraction):
    path, samples = recorded
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap.partial"
    cut.write_bytes(data[: int(len(data) * fraction)])
    ep = read_episode(cut)
    assert not ep.complete and ep.outcome is None and ep.header is not None
    n = len(ep)
    assert 0 < n < len(samples)
    assert np.array_equal(ep.q, [s.q for s in samples[:n]])
    fixed = tmp_path / "fixed.mcap"
    kept, damage = recover(cut, fixed)
    assert kept > 0 and damage
    again = read_episode(fixed)
    assert not again.complete and len(again) == n  # still marked incomplete
    with open(fixed, "rb") as f:  # a valid MCAP: the seeking reader finds its summary
        assert make_reader(f).get_summary() is not None
    assert verify_file(fixed, allow_incomplete=True).ok
    assert not verify_file(fixed).ok
    with pytest.raises(OutputExistsError):
        recover(cut, fixed)


def test_sigkill_loses_at_most_about_a_second(tmp_path) -> None:
    path = tmp_path / "clean_whiteboard_000003.mcap"
    helper = Path(__file__).with_name("record_and_report.py")
    proc = subprocess.Popen(
        [sys.executable, str(helper), str(path)],
        stdout=subprocess.PIPE,
        text=True,
        cwd=Path(__file__).parents[2],
    )
    last = 0.0
    deadline = time.monotonic() + 120
    while last < 4.0 and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        last = float(line)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert last >= 4.0
    assert not path.exists()
    ep = read_episode(partial_path(path))
    assert not ep.complete
    assert ep.time[-1] >= last - 1.0 - 2 / 30  # flushed every second of episode time


def test_plain_mcap_reader_decodes_every_topic(recorded) -> None:
    path, _ = recorded
    seen = set()
    factory = DecoderFactory()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = summary.schemas
        for _schema, channel, message in reader.iter_messages():
            if channel.message_encoding == "json":
                json.loads(message.data)
            else:
                decoder = factory.decoder_for(channel.message_encoding, schemas[channel.schema_id])
                decoded = decoder(message.data)
                headed = getattr(decoded, "transforms", [decoded])  # a TFMessage: each transform
                assert channel.topic == Topic.ROBOT_DESCRIPTION.value or all(
                    hasattr(m, "header") for m in headed
                )
            seen.add(channel.topic)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    expected = {s.topic.value for s in TOPICS if (s.per_sample or s.latched) and not s.lazy}
    assert seen == expected - SHARED_CONTROL_TOPICS  # teleoperation: no policy command
    assert metadata["episode"]["task"] == "pump_bottle"
    assert json.loads(metadata["episode"]["success_strict"]) in (True, False)


def test_same_seed_gives_identical_non_image_channels(tmp_path) -> None:
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    record_short(a, seed=7)
    record_short(b, seed=7)
    ra, rb = read_episode(a, images=False), read_episode(b, images=False)
    for name in (
        "time",
        "q",
        "qd",
        "tau",
        "q_des",
        "wrench_ext",
        "tau_ext",
        "contact_wrench",
        "leader_q",
        "feedback_torque",
        "hand_wrench",
        "cue",
    ):
        assert np.array_equal(getattr(ra, name), getattr(rb, name)), name
    other = tmp_path / "c.mcap"
    record_short(other, seed=8)
    assert not np.array_equal(read_episode(other, images=False).q, ra.q)


def _nan_wrench(channel, message):
    if channel.topic == Topic.WRENCH_EXT.value and _sim_ns(message) > 1_000_000_000:
        data = bytearray(message.data)
        data[-8:] = np.array([np.nan]).tobytes()  # the last float64: torque z
        message.data = bytes(data)
    return message


def _gap(channel, message):
    return None if 1.0e9 < _sim_ns(message) < 1.3e9 else message


def _backwards(channel, message):
    if channel.topic == Topic.JOINT_STATES.value and 1.0e9 < _sim_ns(message) < 1.04e9:
        message.log_time -= int(0.5e9)
    return message


CORRUPTIONS = {
    "missing channel": (dict(drop_topics=(Topic.WRENCH_EXT.value,)), keep_all, "missing channels"),
    "wrong schema": (
        dict(rename_schema={"geometry_msgs/msg/WrenchStamped": "x/msg/Bad"}),
        keep_all,
        "schema",
    ),
    "gap": ({}, _gap, "gap"),
    "non-monotonic": ({}, _backwards, "non-monotonic"),
    "NaN": ({}, _nan_wrench, "NaN"),
}


@pytest.mark.parametrize("case", list(CORRUPTIONS))
def test_verify_and_reader_flag_each_corruption(recorded, tmp_path, case) -> None:
    path, _ = recorded
    kwargs, transform, expected = CORRUPTIONS[case]
    bad = tmp_path / f"{case.replace(' ', '_')}.mcap"
    rewrite(path, bad, transform, **kwargs)
    with pytest.raises(InputFileError) as info:
        read_episode(bad)
    assert expected in str(info.value) and str(bad) in str(info.value)
    row = verify_file(bad)
    assert not row.ok and expected in row.problem


def test_cut_in_the_summary_keeps_every_sample(recorded, tmp_path) -> None:
    path, samples = recorded
    cut = tmp_path / "nosummary.mcap"
    cut.write_bytes(path.read_bytes()[:-40])
    ep = read_episode(cut)
    assert not ep.complete and len(ep) == len(samples)
    fixed = tmp_path / "fixed.mcap"
    recover(cut, fixed)
    assert read_episode(fixed).complete  # every sample and the final record survived


def test_cut_inside_the_first_chunk_is_one_clear_error(recorded, tmp_path) -> None:
    path, _ = recorded
    cut = tmp_path / "early.mcap.partial"
    cut.write_bytes(path.read_bytes()[:2000])
    with pytest.raises(InputFileError, match="before its first complete chunk"):
        read_episode(cut)


def test_not_mcap_and_missing_file(tmp_path) -> None:
    text = tmp_path / "notes.mcap"
    text.write_text("hello, not an mcap file\n" * 10)
    with pytest.raises(InputFileError, match="not an MCAP file"):
        read_episode(text)
    assert not verify_file(text).ok
    with pytest.raises(InputFileError, match="no such file"):
        read_episode(tmp_path / "absent.mcap")
