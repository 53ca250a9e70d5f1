"""``vtb inspect`` decodes only the topics its metrics use: the same metrics as reading every
topic, the file still checked as a whole, a missing channel refused in one line."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import InputFileError
from dataset.quality.compute import episode_metrics
from dataset.quality.recording_signals import METRIC_TOPICS, from_recording
from recorder.aligned_channels import read_channels
from recorder.reader import EPISODE_TOPICS, read_episode
from recorder.ros2_types import Topic
from teleop.disturbance.spec import parse_disturb
from tests.bad_input.refusal import assert_refused
from tests.recorder.helpers import SHORT, keep_all, record_short, rewrite

DISTURB = "approach:0.012,contact:0.004,press:0.4"


@pytest.fixture(scope="module")
def disturbed(tmp_path_factory):
    path = tmp_path_factory.mktemp("disturbed") / "pump_bottle_000004.mcap"
    record_short(path, seed=4, config=SHORT, disturb=parse_disturb(DISTURB))
    return path


def _episodes(recordings, disturbed):
    return [*sorted(recordings.glob("*.mcap")), disturbed]


def test_the_selected_read_gives_the_metrics_of_the_full_read(recordings, disturbed) -> None:
    for path in _episodes(recordings, disturbed):
        selected, full = from_recording(path), from_recording(path, EPISODE_TOPICS)
        assert episode_metrics(selected) == episode_metrics(full), path.name
        ep = read_episode(path, images=False)
        np.testing.assert_array_equal(selected.wrench, ep.wrench_ext)
        np.testing.assert_array_equal(selected.desired, ep.pose_desired[:, :3])
        np.testing.assert_array_equal(selected.executed, ep.pose_executed[:, :3])
        np.testing.assert_array_equal(selected.cue, ep.cue)
        np.testing.assert_array_equal(selected.time, ep.time)
        if ep.disturbance is None:
            assert selected.disturbance is None
        else:
            np.testing.assert_array_equal(selected.disturbance, ep.disturbance)
    assert from_recording(disturbed).disturbance is not None  # the case was exercised


def test_only_the_chosen_topics_are_decoded(recordings) -> None:
    path = recordings / "pump_bottle_000001.mcap"
    ch = read_channels(path, METRIC_TOPICS)
    assert set(ch.messages) <= METRIC_TOPICS
    assert ch.has(Topic.WRENCH_EXT) and not ch.has(Topic.JOINT_STATES)
    with pytest.raises(LookupError, match="was not chosen"):
        ch.joints(Topic.JOINT_STATES, "position", 9)
    assert len(ch) == len(read_episode(path, images=False))


def test_an_undecoded_channel_missing_samples_is_still_refused(recordings, tmp_path) -> None:
    src = recordings / "pump_bottle_000001.mcap"
    origin = read_channels(src, ()).header.start_time_ns
    bad = tmp_path / "pump_bottle_000001.mcap"

    def drop_command(channel, message):
        late = message.log_time - origin > 1_000_000_000
        return None if channel.topic == Topic.JOINT_COMMAND.value and late else message

    rewrite(src, bad, drop_command)
    with pytest.raises(InputFileError, match="/follower/joint_command has .* samples") as info:
        from_recording(bad)
    assert str(bad) in str(info.value)


@pytest.mark.parametrize("topic", [Topic.WRENCH_EXT, Topic.JOINT_STATES, Topic.CONTACT_WRENCH])
def test_a_missing_channel_is_one_line_naming_the_file_and_the_channel(
    recordings, tmp_path, capsys, topic
) -> None:
    """A metric's topic, the grid's and one inspect never decodes: each refused alike."""
    folder = tmp_path / "data"
    folder.mkdir()
    bad = folder / "pump_bottle_000001.mcap"
    rewrite(recordings / "pump_bottle_000001.mcap", bad, keep_all, drop_topics=(topic.value,))
    out = tmp_path / "q.json"
    line = assert_refused(
        capsys, ["inspect", str(folder), "--json", str(out)], str(bad), [folder], [out]
    )
    assert f"missing channels: {topic.value}" in line
