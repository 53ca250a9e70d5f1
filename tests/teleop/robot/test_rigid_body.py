"""The compiled dynamics pass gives pinocchio's M qd, C^T qd, C qd + g and g, for every tool."""

import numpy as np
import pinocchio as pin
import pytest

from core.errors import VtbError
from teleop.robot.panda_model import PandaDynamics
from teleop.robot.rigid_body import TreeModel, dynamics_terms
from teleop.tasks.registry import TASKS


@pytest.mark.parametrize("task", ["pump_bottle", "insert_plug", "clean_whiteboard"])
def test_terms_equal_pinocchio(task: str) -> None:
    dynamics = PandaDynamics(TASKS.create(task).tool)  # fingertips, the plug, the eraser
    model, data = dynamics.model, dynamics.data
    tree = TreeModel.of(model)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = np.r_[rng.uniform(-2.5, 2.5, 7), rng.uniform(0.0, 0.04, 2)]
        qd = rng.normal(0.0, 1.5, 9)
        mass = dynamics.mass_matrix(q)
        coriolis = pin.computeCoriolisMatrix(model, data, q, qd)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        momentum, coriolis_t_qd, nle, g = dynamics_terms(
            tree.floats, tree.ints, tree.gravity, q, qd
        )
        assert np.abs(momentum - mass @ qd).max() < 1e-12
        assert np.abs(coriolis_t_qd - coriolis.T @ qd).max() < 1e-12
        assert np.abs(nle - pin.nonLinearEffects(model, data, q, qd)).max() < 1e-12
        assert np.abs(g - gravity).max() < 1e-12
    assert np.abs(coriolis_t_qd - coriolis @ qd).max() > 1e-3  # C^T qd is not C qd here


def test_a_joint_it_cannot_handle_is_refused() -> None:
    model = pin.Model()
    model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "rx")  # revolute about x
    with pytest.raises(VtbError, match="neither RZ nor prismatic"):
        TreeModel.of(model)
