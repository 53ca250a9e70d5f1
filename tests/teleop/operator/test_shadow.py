"""Shadow labels: the policy drives alone, the operator labels every frame and never takes over."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from recorder.reader import read_episode
from recorder.record import record_episode
from teleop.config import HOME_Q, CameraConfig, TeleopConfig
from teleop.operator.shadow import shadow_operator
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import HoldSource, ShortPressSource, SwaySource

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


def test_a_label_answers_what_its_correction_would_do_and_does_not_wind_up() -> None:
    """A policy 1 cm off the aim that presses short: the operator's sight and force loops see
    their correction's effect (as in shared control), so the label corrects the lateral
    error instead of integrating it, and asks at most the depth at which the follower's
    impedance would give the operator's largest force. Without that it runs away (tens of
    centimetres in 10 s)."""
    config = TeleopConfig(max_duration=10.0)
    shift = np.array([0.01, 0.0, 0.0])

    def make(task, visible, seed):
        plan = task.plan(visible)
        policy = ShortPressSource(np.asarray(plan.above), plan.contact_height, shift, -0.004, 10.0)
        return shadow_operator(policy, task, visible, episode_rngs(seed)[1], config)

    with Episode(TASK, 3, config, render=False, source_factory=make) as episode:
        samples = list(episode.samples())
        follower, source = episode.follower, episode.source
        stiffness = np.asarray(config.impedance.stiffness)
        force_max = source.operator.plan.force_max
    pressing = [s for s in samples if s.phase == "shadow-regulate" and s.time > 5.0]
    assert len(pressing) > 60  # the follower touched and the operator pressed for 2 s or more
    for s in pressing:
        gap = follower.tool_pose(s.label[:7])[0] - follower.tool_pose(s.q_des)[0]
        assert abs(gap[0] + shift[0]) < 0.015 and abs(gap[1]) < 0.01, gap  # back on the aim
        jac = follower.dynamics.tool_jacobian(np.r_[s.q_des, s.q[7:]])[2, :7]
        k_z = 1.0 / float(jac @ (jac / stiffness))
        assert -gap[2] < 1.15 * force_max / k_z + 0.005, (gap, force_max / k_z)
