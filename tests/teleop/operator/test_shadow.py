"""Shadow labels: the policy drives alone, the operator labels every frame and never takes over."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from recorder.reader import read_episode
from recorder.record import record_episode
from teleop.config import HOME_Q, CameraConfig, TeleopConfig
from teleop.operator.shadow import shadow_operator
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import HoldSource, SwaySource

TASK = "pump_bottle"


def _factory(policy_of, config):
    def make(task, visible, seed):
        return shadow_operator(policy_of(), task, visible, episode_rngs(seed)[1], config)

    return make


def test_the_operator_labels_every_frame_and_never_takes_over() -> None:
    config = TeleopConfig(max_duration=8.0)
    factory = _factory(lambda: HoldSource(60.0), config)
    with Episode(TASK, 3, config, render=False, source_factory=factory) as episode:
        samples = list(episode.samples())
        plan = episode.task.plan(dict(episode.variation.visible))
        follower = episode.follower
    home = np.asarray(HOME_Q)
    assert all(s.label is not None and s.label.shape == (8,) for s in samples)
    for s in samples:
        np.testing.assert_array_equal(s.q_des, home)  # the follower tracks the policy alone
        np.testing.assert_allclose(s.label[:7], s.leader.q, atol=0)  # the label is the leader
    # The operator works through its task as if in control: its label leaves home for the
    # site above the object while the follower holds.
    above = np.asarray(plan.above, dtype=float)
    start = follower.tool_pose(samples[0].label[:7])[0]
    nearest = min(
        float(np.linalg.norm(follower.tool_pose(s.label[:7])[0][:2] - above[:2])) for s in samples
    )
    assert nearest < 0.3 * float(np.linalg.norm(start[:2] - above[:2])) + 0.01
    assert np.abs(samples[-1].q[:7] - home).max() < 0.05  # and the robot stayed home


def test_shadow_labels_are_recorded_and_become_the_action(tmp_path: Path) -> None:
    from dataset.features import ACTION, POLICY_COMMAND, episode_frames

    config = TeleopConfig(max_duration=2.0, camera=CameraConfig(width=64, height=48))
    path = tmp_path / "pump_bottle_000003.mcap"
    with Episode(TASK, 3, config, source_factory=_factory(SwaySource, config)) as episode:
        record_episode(episode, path, source="test-policy")
    ep = read_episode(path)
    assert ep.label is not None and ep.label.shape == (len(ep), 8)
    assert np.isfinite(ep.label).all()
    assert not np.allclose(ep.label[:, :7], ep.q_des)  # a label, not the policy's command
    frames = episode_frames(ep).values
    np.testing.assert_allclose(frames[ACTION], ep.label, atol=1e-6)
    np.testing.assert_allclose(frames[POLICY_COMMAND][:, :7], ep.q_des, atol=1e-6)
