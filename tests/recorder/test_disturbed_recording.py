"""A disturbed demonstration's recording: its own topics with the SPEC, the operator's labels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap.reader import make_reader

from recorder.reader import read_episode
from recorder.ros2_types import DISTURBANCE_TOPICS
from teleop.disturbance.spec import parse_disturb
from tests.recorder.helpers import SHORT, record_short

SPEC = "approach:0.012,contact:0.004,press:0.4"


def _channels(path: Path) -> dict[str, dict[str, str]]:
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return {c.topic: dict(c.metadata) for c in summary.channels.values()}


def test_the_disturbance_is_recorded_on_its_own_topics(tmp_path: Path) -> None:
    path = tmp_path / "pump_bottle_000004.mcap"
    samples = record_short(path, seed=4, disturb=parse_disturb(SPEC))
    channels = _channels(path)
    for topic in DISTURBANCE_TOPICS:
        assert channels[topic.value] == {"spec": SPEC}
    ep = read_episode(path)
    assert ep.header is not None and ep.header.disturbance == SPEC
    assert ep.disturbance is not None and ep.disturbance.shape == (len(ep), 3)
    assert ep.disturbance_joints is not None and ep.disturbance_joints.shape == (len(ep), 7)
    written = np.array([s.disturbance.offset for s in samples])
    np.testing.assert_allclose(ep.disturbance, written[: len(ep)])
    assert np.abs(ep.disturbance).max() > 1e-3
    # The command recorded is the operator's own: the leader's joints, not the tracked sum.
    assert ep.leader_q is not None
    np.testing.assert_allclose(ep.q_des, ep.leader_q)
    assert not np.allclose(ep.q_des + ep.disturbance_joints, ep.leader_q)


def test_without_disturbance_nothing_is_added(tmp_path: Path) -> None:
    path = tmp_path / "pump_bottle_000004.mcap"
    record_short(path, seed=4, config=SHORT)
    channels = _channels(path)
    assert not {t.value for t in DISTURBANCE_TOPICS} & set(channels)
    ep = read_episode(path)
    assert ep.disturbance is None and ep.header is not None and ep.header.disturbance == ""
    assert "disturbance" not in ep.header.to_record()
