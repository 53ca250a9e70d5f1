"""The compiled 1 kHz kernels against the NumPy formulas they replaced, to rounding."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from teleop.config import HOME_Q, LeaderConfig
from teleop.operator.scripted import (
    HAND_DAMPING,
    HAND_ROT_DAMPING,
    HAND_ROT_STIFFNESS,
    HAND_STIFFNESS,
    ScriptedOperator,
)
from teleop.robot.follower import Follower
from teleop.robot.leader import Leader
from teleop.robot.small_linalg import damped_wrench_map, nullspace_projector
from teleop.tasks.registry import TASKS
from tests.teleop.helpers import apply_at_tool, follower_in_empty_scene


def _jacobians() -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    full = [rng.normal(size=(6, 7)) for _ in range(20)]
    deficient = []
    for jac in full[:5]:
        jac = jac.copy()
        jac[5] = 0.5 * jac[4]  # rank 5: one singular value is dropped by the cutoff
        deficient.append(jac)
    return full + deficient


@pytest.mark.parametrize("jac", _jacobians())
def test_small_linalg_agrees_with_numpy(jac: np.ndarray) -> None:
    reference = np.eye(7) - jac.T @ np.linalg.pinv(jac, rcond=1e-3).T
    assert np.abs(nullspace_projector(jac, 1e-3) - reference).max() < 1e-12
    damped = jac @ jac.T + 1e-2 * np.eye(6)  # well conditioned, to compare the solvers
    assert np.allclose(damped_wrench_map(jac, 1e-2), np.linalg.solve(damped, jac), atol=1e-12)


def _reference_step(f: Follower, state: dict) -> None:
    """The follower's step as NumPy and pinocchio computed it before the kernel (the original
    code, on copies of the controller's state)."""
    f._measure()
    q, qd, pm, pd = f.q, f.qd, f._pin_model, f._pin_data
    mass = pin.crba(pm, pd, q)
    lower = np.tril_indices(9, -1)
    mass[lower] = mass.T[lower]
    coriolis = pin.computeCoriolisMatrix(pm, pd, q, qd)
    gravity = pin.computeGeneralizedGravity(pm, pd, q)
    nle = coriolis @ qd + gravity
    imp = f.impedance
    raw = imp.stiffness * (f.q_des - q[:7]) - imp.damping * qd[:7] + nle[:7]
    prev = state["previous"]
    tau = np.empty(9)
    arm = np.minimum(np.maximum(raw, prev - imp.max_delta), prev + imp.max_delta)
    tau[:7] = np.minimum(np.maximum(arm, -imp.limit), imp.limit)
    state["previous"] = tau[:7].copy()
    grip = f.config.gripper
    finger = grip.stiffness * (f.gripper_command - q[7:]) - grip.damping * qd[7:]
    tau[7:] = np.clip(finger, -grip.force_limit, grip.force_limit) + nle[7:]
    obs = f.observer
    known = tau + coriolis.T @ qd - gravity - obs.joint_damping * qd + state["residual"]
    state["integral"] = state["integral"] + known * f.dt
    state["residual"] = obs.gain * (mass @ qd - obs.p0 - state["integral"])
    if state["steps"] % 10 == 0:
        jac = pin.computeFrameJacobian(
            pm, pd, q, f.dynamics.tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )[:, :7]
        a = jac @ jac.T + f.config.observer.wrench_regularisation * np.eye(6)
        state["map"] = np.linalg.solve(a, jac)
    state["steps"] += 1
    state["tau_ext"] = -state["residual"][:7]
    state["wrench"] = state["map"] @ state["tau_ext"]
    f.data.ctrl[:9] = tau
    mujoco.mj_step(f.model, f.data)


def test_follower_step_matches_the_numpy_control_law() -> None:
    ours, theirs = follower_in_empty_scene(seed=3), follower_in_empty_scene(seed=3)
    state = {
        "previous": theirs.impedance.previous.copy(),
        "integral": np.zeros(9),
        "residual": np.zeros(9),
        "steps": 0,
    }
    target = np.asarray(HOME_Q) + np.array([0.2, -0.1, 0.1, 0.3, -0.2, 0.1, 0.3])
    for follower in (ours, theirs):
        follower.command(target, 0.03)  # a far target: the rate limiter and saturation act
    for step in range(600):
        push = np.array([0.0, 10.0 * np.sin(step / 50.0), -15.0])
        apply_at_tool(ours, push)
        apply_at_tool(theirs, push)
        ours.step()
        _reference_step(theirs, state)
    assert np.abs(ours.data.qpos - theirs.data.qpos).max() < 1e-9
    assert np.abs(ours.tau_ext - state["tau_ext"]).max() < 1e-8
    assert np.abs(ours.wrench_ext - state["wrench"]).max() < 1e-8
    assert np.abs(ours.tau_ext).max() > 1.0  # the push was felt: the comparison means something


def test_leader_and_hand_kernels_match_numpy() -> None:
    task = TASKS.create("pump_bottle")
    leader = Leader(task.tool, LeaderConfig(), 0.001)
    leader.reset(np.asarray(HOME_Q))
    operator = ScriptedOperator(
        task.plan({"bottle_x": 0.5, "bottle_y": 0.0}), np.random.default_rng(2)
    )
    operator.reset(leader)
    operator._target = operator._target + np.array([0.02, -0.01, -0.03])
    rng = np.random.default_rng(4)
    for step in range(50):
        t = 0.001 * step
        wrench = operator.hand_wrench(t, leader)
        # The hand's spring-damper, as NumPy computed it.
        twist = leader.tool_twist
        r = operator._rotation @ leader.tool_rotation.T
        axis = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
        tremor = operator._tremor_amp * np.sin(operator._tremor_omega * t + operator._tremor_phase)
        expected = np.empty(6)
        expected[:3] = HAND_STIFFNESS * (operator._target + tremor - leader.tool_position)
        expected[:3] -= HAND_DAMPING * twist[:3]
        expected[3:] = HAND_ROT_STIFFNESS * axis - HAND_ROT_DAMPING * twist[3:]
        assert np.abs(wrench - expected).max() < 1e-10
        tau_ext = rng.normal(size=7)
        steps = leader._steps
        q_before = leader.q.copy()
        leader.step(wrench, tau_ext)
        if steps % 10 == 0:
            continue  # the projector was refreshed inside the step: compared by the test above
        posture = leader._nullspace @ (
            leader.config.nullspace_stiffness * (leader._home - q_before)
        )
        expected_ctrl = -leader.config.feedback_gain * tau_ext + posture
        assert np.abs(leader.data.ctrl[:7] - expected_ctrl).max() < 1e-12
        assert np.allclose(leader.feedback_torque, -tau_ext)
    assert np.abs(leader.q - np.asarray(HOME_Q)).max() > 1e-4  # the hand moved the leader
