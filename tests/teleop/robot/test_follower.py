"""Follower impedance, torque limits, observer and the stiffness-predicted offset."""

import numpy as np
import pytest

from teleop.config import HOME_Q, ImpedanceConfig
from teleop.robot.geoms import RobotGeoms
from teleop.robot.ground_truth import contact_wrench
from teleop.robot.impedance import JointImpedance
from teleop.session import Episode
from tests.teleop.helpers import (
    apply_at_tool,
    follower_in_empty_scene,
    ik_step,
    predicted_offset,
    run,
)


def test_impedance_at_rest_holds_the_pose() -> None:
    follower = follower_in_empty_scene()
    run(follower, 2.0)
    assert np.abs(follower.data.qpos[:7] - np.asarray(HOME_Q)).max() < 1e-3
    assert np.abs(follower.tau_ext).max() < 0.2  # only sensor noise
    assert not follower.reflex.tripped


def test_torque_rate_and_saturation_limits() -> None:
    cfg = ImpedanceConfig()
    imp = JointImpedance(cfg, np.ones(7), dt=0.001)
    imp.reset(np.zeros(7))
    far = np.full(7, 10.0)
    tau = imp.torque(far, np.zeros(7), np.zeros(7), np.zeros(7))
    assert np.allclose(np.abs(tau), cfg.torque_rate_limit * 0.001)  # 1 Nm per 1 ms step
    for _ in range(200):
        tau = imp.torque(far, np.zeros(7), np.zeros(7), np.zeros(7))
    assert np.allclose(tau, cfg.torque_limit)


@pytest.mark.parametrize("force", [[0.0, 0.0, -20.0], [15.0, -10.0, 5.0]])
def test_known_tool_force_is_estimated_within_5_percent(force: list[float]) -> None:
    follower = follower_in_empty_scene()
    applied = np.asarray(force)
    for _ in range(1500):
        apply_at_tool(follower, applied)
        follower.step()
    # Franka sign: the estimate is what the robot exerts, the opposite of the applied force.
    estimate = -follower.wrench_ext[:3]
    assert np.linalg.norm(estimate - applied) < 0.05 * np.linalg.norm(applied)


def test_pressing_a_table_estimate_agrees_with_ground_truth_and_stiffness() -> None:
    follower = follower_in_empty_scene()
    # Lower the desired tool point to 2 cm below the table top: the fingertips press it.
    q_des = np.asarray(HOME_Q, dtype=float).copy()
    start, _ = follower.tool_pose(q_des)
    robot = RobotGeoms.of(follower.model)
    for i in range(1, 301):
        goal = start + (np.array([start[0], start[1], -0.02]) - start) * min(i / 250, 1.0)
        q_des = ik_step(follower, q_des, goal)
        follower.command(q_des, 0.0)
        run(follower, 0.01)
    run(follower, 1.0)
    assert not follower.reflex.tripped
    estimate = follower.wrench_ext[:3]
    point = follower.dynamics.tool_pose(follower.data.qpos[:9].copy())[0]
    truth = contact_wrench(follower.model, follower.data, robot, point)[:3]
    assert truth[2] < -20.0  # pressing down: Franka sign is negative z
    assert np.linalg.norm(estimate - truth) < 0.05 * np.linalg.norm(truth)
    # The desired-minus-executed offset is what the joint stiffness predicts for that force.
    pos_des, _ = follower.tool_pose(q_des)
    pos_exe = follower.data.site_xpos[follower.model.site("tool").id]
    predicted = predicted_offset(follower, -truth)  # the table pushes the robot with -truth
    measured = pos_exe - pos_des
    assert measured[2] == pytest.approx(predicted[2], rel=0.15)


def test_forty_newtons_take_several_centimetres_of_offset() -> None:
    follower = follower_in_empty_scene()
    offset = predicted_offset(follower, np.array([0.0, 0.0, 40.0]))  # 40 N up on the tool
    assert offset[2] > 0.03


def test_reflex_stops_and_holds_and_records_the_event() -> None:
    follower = follower_in_empty_scene()
    for _ in range(300):
        apply_at_tool(follower, np.array([0.0, 0.0, -150.0]))
        follower.step()
        if follower.reflex.tripped:
            break
    assert follower.reflex.tripped
    held = follower.data.qpos[:7].copy()
    event = follower.reflex.event
    assert event is not None and "force" in event.reason and event.time < 0.3
    follower.command(np.asarray(HOME_Q) + 0.2, 0.0)
    follower.data.xfrc_applied[:] = 0.0
    run(follower, 0.5)
    assert np.abs(follower.data.qpos[:7] - held).max() < 0.05  # ignores new commands


def test_samples_keep_their_readings_while_the_follower_overwrites_its_buffers() -> None:
    # The control kernel writes the measured joints and the estimates in place each step;
    # a sample must hold copies, or every recorded sample would show the last step.
    with Episode("pump_bottle", 0, render=False) as episode:
        samples = episode.samples()
        first, second = next(samples), next(samples)
        kept = first.q.copy(), first.wrench_ext.copy()
        for _ in range(3):
            next(samples)
        f = episode.follower
        for mine, buffer in [
            (first.q, f.q),
            (first.qd, f.qd),
            (first.wrench_ext, f.wrench_ext),
            (first.tau_ext, f.tau_ext),
        ]:
            assert not np.shares_memory(mine, buffer)
    assert np.array_equal(first.q, kept[0]) and np.array_equal(first.wrench_ext, kept[1])
    assert not np.array_equal(first.qd, second.qd)  # the buffers did move on
