"""The leader Panda: its own MuJoCo model that touches nothing, gravity-compensated and
back-driven by the operator's hand, with the follower's contact reflected onto it."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from teleop.config import ARM_DOF, LeaderConfig
from teleop.panda_model import PandaDynamics, ToolSpec, panda_spec

NULLSPACE_PERIOD = 10
"""Steps between updates of the null-space projector of the posture torque."""


class Leader:
    """Joint torques: gravity (by the simulator's gravcomp) + feedback + null-space posture;
    the operator's hand wrench enters as an applied external force at the tool point."""

    def __init__(self, tool: ToolSpec, config: LeaderConfig, timestep: float) -> None:
        spec = panda_spec(tool, collide=False, joint_damping=np.asarray(config.joint_damping))
        spec.option.timestep = timestep
        for body in spec.bodies:
            body.gravcomp = 1.0
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.config = config
        self.dynamics = PandaDynamics(tool)
        self.feedback_torque = np.zeros(ARM_DOF)
        """Nm (7,), the reflected contact torque applied by the leader's motors."""
        self.hand_wrench = np.zeros(6)
        """N, Nm (6,), the operator's wrench at the tool point, base frame."""
        self._home = np.zeros(ARM_DOF)
        self._jac = np.zeros((6, 9))
        self._nullspace = np.eye(ARM_DOF)
        self._steps = 0

    def reset(self, q_home: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:ARM_DOF] = q_home
        self._home = np.asarray(q_home, dtype=float).copy()
        mujoco.mj_forward(self.model, self.data)
        self.feedback_torque[:] = 0.0
        self.hand_wrench[:] = 0.0
        self._steps = 0
        self.update_kinematics()

    @property
    def q(self) -> np.ndarray:
        """Leader arm joints, rad (7,): the follower's desired joints."""
        return self.data.qpos[:ARM_DOF]

    def update_kinematics(self) -> None:
        """Tool pose, Jacobian (6, 9) and twist of the leader at its current state."""
        q = self.data.qpos[:9]
        dyn = self.dynamics
        self._jac = pin.computeFrameJacobian(
            dyn.model, dyn.data, q, dyn.tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        placement = dyn.data.oMf[dyn.tool_frame]  # updated by computeFrameJacobian
        self.tool_position = placement.translation.copy()
        self.tool_rotation = placement.rotation.copy()
        self.tool_twist = self._jac @ self.data.qvel[:9]

    @property
    def jacobian(self) -> np.ndarray:
        """Tool-point Jacobian of the arm joints, (6, 7), base frame."""
        return self._jac[:, :ARM_DOF]

    def step(self, hand_wrench: np.ndarray, follower_tau_ext: np.ndarray) -> None:
        """Advance one step with the hand wrench (6,) and the follower's tau_ext_hat (7,)."""
        self.hand_wrench = hand_wrench
        # tau_ext_hat is what the follower exerts on the scene; the operator must feel the
        # scene pushing back, hence the minus sign.
        self.feedback_torque = -self.config.feedback_gain * follower_tau_ext
        jac = self.jacobian
        if self._steps % NULLSPACE_PERIOD == 0:
            self._nullspace = np.eye(ARM_DOF) - jac.T @ np.linalg.pinv(jac, rcond=1e-3).T
        self._steps += 1
        nullspace = self._nullspace @ (self.config.nullspace_stiffness * (self._home - self.q))
        d = self.data
        d.qfrc_applied[:ARM_DOF] = jac.T @ hand_wrench
        d.ctrl[:ARM_DOF] = self.feedback_torque + nullspace
        mujoco.mj_step(self.model, d)
        self.update_kinematics()
