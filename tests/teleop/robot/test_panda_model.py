"""MuJoCo and pinocchio load one URDF and must agree on M, g and the tool Jacobian."""

import mujoco
import numpy as np
import pytest

from teleop.robot.panda_model import TOOL_FRAME, PandaDynamics, ToolSpec, panda_spec

TOOLS = [ToolSpec(), ToolSpec("eraser", 0.12, 0.1, (0.03, 0.05, 0.02))]


@pytest.mark.parametrize("tool", TOOLS, ids=lambda t: t.name)
def test_mujoco_and_pinocchio_agree(tool: ToolSpec) -> None:
    model = panda_spec(tool, collide=True).compile()
    data = mujoco.MjData(model)
    dyn = PandaDynamics(tool)
    rng = np.random.default_rng(0)
    site = model.site(TOOL_FRAME).id
    for _ in range(5):
        q = rng.uniform(model.jnt_range[:, 0], model.jnt_range[:, 1])
        data.qpos[:] = q
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        mass = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass)
        assert np.abs(mass - dyn.mass_matrix(q)).max() < 1e-6
        assert np.abs(data.qfrc_bias - dyn.gravity(q)).max() < 1e-6
        jp, jr = np.zeros((3, 9)), np.zeros((3, 9))
        mujoco.mj_jacSite(model, data, jp, jr, site)
        assert np.abs(np.vstack([jp, jr]) - dyn.tool_jacobian(q)).max() < 1e-6
        assert np.abs(data.site_xpos[site] - dyn.tool_pose(q)[0]).max() < 1e-9


def test_tool_jacobian_matches_finite_differences() -> None:
    dyn = PandaDynamics(ToolSpec())
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.6, 0.02, 0.02])
    jac = dyn.tool_jacobian(q)
    eps = 1e-6
    for j in range(7):
        dq = np.zeros(9)
        dq[j] = eps
        p1, _ = dyn.tool_pose(q + dq)
        p0, _ = dyn.tool_pose(q - dq)
        assert np.allclose((p1 - p0) / (2 * eps), jac[:3, j], atol=1e-6)


def test_total_mass_is_the_urdf_mass() -> None:
    model = panda_spec(ToolSpec(), collide=True).compile()
    assert model.body_mass.sum() == pytest.approx(17.45, abs=0.01)
