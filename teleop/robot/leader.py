"""The leader Panda: its own MuJoCo model that touches nothing, gravity-compensated and
back-driven by the operator's hand, with the follower's contact reflected onto it."""

from __future__ import annotations

import mujoco
import numpy as np
from numba import njit

from teleop.command_source import LeaderState
from teleop.config import ARM_DOF, LeaderConfig
from teleop.robot.panda_model import HAND_BODY, TOOL_FRAME, ToolSpec, panda_spec
from teleop.robot.small_linalg import nullspace_projector

NULLSPACE_PERIOD = 10
"""Steps between updates of the Jacobian and the null-space projector (100 Hz)."""
PINV_RCOND = 1e-3
"""Singular values below this fraction of the largest are dropped from the projector."""


@njit(cache=True)
def _leader_torques(
    nullspace: np.ndarray,
    stiffness: float,
    home: np.ndarray,
    q: np.ndarray,
    follower_tau_ext: np.ndarray,
    gain: float,
    ctrl: np.ndarray,
    qfrc_applied: np.ndarray,
    feedback: np.ndarray,
) -> None:
    """Motor torques ``ctrl`` (7,) = feedback + N (k (home - q)), with the feedback torque
    -k_fb tau_ext (7,), Nm, written into ``feedback``; clears ``qfrc_applied`` for the hand's
    wrench. Compiled: 1 kHz, in place (a returned array costs a microsecond to box)."""
    n = home.shape[0]
    spring = np.empty(n)
    for i in range(n):
        feedback[i] = -gain * follower_tau_ext[i]
        spring[i] = stiffness * (home[i] - q[i])
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += nullspace[i, k] * spring[k]
        ctrl[i] = feedback[i] + s
    qfrc_applied[:] = 0.0


class Leader:
    """Joint torques: gravity (by the simulator's gravcomp) + feedback + null-space posture;
    the operator's hand wrench enters as an applied external wrench at the tool point.

    The tool pose and twist come from MuJoCo's own kinematics of the last step; the tool
    Jacobian (for the posture projector and for the felt wrench) is refreshed at 100 Hz.
    """

    def __init__(self, tool: ToolSpec, config: LeaderConfig, timestep: float) -> None:
        spec = panda_spec(tool, collide=False, joint_damping=np.asarray(config.joint_damping))
        spec.option.timestep = timestep
        for body in spec.bodies:
            body.gravcomp = 1.0
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.config = config
        self._site = self.model.site(TOOL_FRAME).id
        self._hand = self.model.body(HAND_BODY).id
        self.feedback_torque = np.zeros(ARM_DOF)
        """Nm (7,), the reflected contact torque applied by the leader's motors."""
        self.hand_wrench = np.zeros(6)
        """N, Nm (6,), the operator's wrench at the tool point, base frame."""
        self._home = np.zeros(ARM_DOF)
        self._jac = np.zeros((6, self.model.nv))
        self._nullspace = np.eye(ARM_DOF)
        self._velocity = np.zeros(6)
        self._steps = 0
        d = self.data  # views: MjData never reallocates
        self._site_xpos, self._site_xmat = d.site_xpos[self._site], d.site_xmat[self._site]
        self._qpos, self._ctrl, self._qfrc = d.qpos[:ARM_DOF], d.ctrl[:ARM_DOF], d.qfrc_applied
        body = int(self.model.site_bodyid[self._site])
        self._cvel, self._root_com = d.cvel[body], d.subtree_com[self.model.body_rootid[body]]

    def reset(self, q_home: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:ARM_DOF] = q_home
        self._home = np.asarray(q_home, dtype=float).copy()
        mujoco.mj_forward(self.model, self.data)
        self.feedback_torque[:] = 0.0
        self.hand_wrench = np.zeros(6)  # step keeps a reference to the hand's own buffer
        self._steps = 0
        self._refresh_jacobian()

    @property
    def q(self) -> np.ndarray:
        """Leader arm joints, rad (7,): the follower's desired joints (a view of the state)."""
        return self._qpos

    @property
    def tool_position(self) -> np.ndarray:
        """Tool point, m (3,), base frame (a view of the state)."""
        return self._site_xpos

    @property
    def tool_rotation(self) -> np.ndarray:
        """Tool orientation (3, 3), base frame."""
        return self._site_xmat.reshape(3, 3)

    @property
    def tool_rotation_flat(self) -> np.ndarray:
        """Tool orientation, row-major (9,), base frame (a view of the state)."""
        return self._site_xmat

    def state(self) -> LeaderState:
        """A copy of the leader's state for the recorder (30 Hz, not the 1 kHz loop)."""
        d = self.data
        return LeaderState(
            q=d.qpos[:7].copy(),
            qd=d.qvel[:7].copy(),
            feedback_torque=self.feedback_torque.copy(),
            hand_wrench=np.asarray(self.hand_wrench, dtype=float).copy(),
        )

    def tool_velocity(self) -> np.ndarray:
        """MuJoCo's [w, v] of the tool point (6,), rad/s and m/s, base frame; one buffer,
        overwritten by the next call."""
        mujoco.mj_objectVelocity(
            self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._site, self._velocity, 0
        )
        return self._velocity

    @property
    def tool_velocity_terms(self) -> tuple[np.ndarray, np.ndarray]:
        """What :meth:`tool_velocity` is made of, as views of the state: the tool body's
        ``cvel`` (6,), [w, v] at the subtree centre of mass, and that centre (3,), m. The tool
        velocity is [w, v - (tool_position - centre) x w] (``mj_objectVelocity``'s formula)."""
        return self._cvel, self._root_com

    @property
    def tool_twist(self) -> np.ndarray:
        """[v, w] of the tool point (6,), m/s and rad/s, base frame."""
        velocity = self.tool_velocity()
        return np.concatenate([velocity[3:], velocity[:3]])

    @property
    def jacobian(self) -> np.ndarray:
        """Tool-point Jacobian of the arm joints, (6, 7), base frame (refreshed at 100 Hz)."""
        return self._jac[:, :ARM_DOF]

    def _refresh_jacobian(self) -> None:
        mujoco.mj_jacSite(self.model, self.data, self._jac[:3], self._jac[3:], self._site)
        # N = I - J^T pinv(J)^T = I - pinv(J) J, compiled (NumPy's pinv costs 20-30 us here).
        self._nullspace = nullspace_projector(self.jacobian, PINV_RCOND)

    def servo(self, q: np.ndarray, follower_tau_ext: np.ndarray) -> None:
        """Shared control, passive hand: a stiff position servo puts the leader at ``q`` (7,)
        rad (the policy's command) for this step; the reflected torque is computed as in
        :meth:`step`, so the riding hand feels the contact. Velocity by finite difference."""
        d = self.data
        dt = self.model.opt.timestep
        d.qvel[:ARM_DOF] = (np.asarray(q) - d.qpos[:ARM_DOF]) / dt
        d.qpos[:ARM_DOF] = q
        self.hand_wrench = np.zeros(6)
        self.feedback_torque = -self.config.feedback_gain * follower_tau_ext
        if self._steps % NULLSPACE_PERIOD == 0:
            self._refresh_jacobian()
        self._steps += 1
        mujoco.mj_forward(self.model, d)

    def ride(self, dq: np.ndarray) -> None:
        """Carry the leader along by ``dq`` (7,) rad, the policy's change of command, before a
        :meth:`step` in which the operator's hand pushes its correction on top."""
        self.data.qpos[:ARM_DOF] += dq
        self._home = self._home + dq  # the posture spring rides along, not against the policy

    def step(self, hand_wrench: np.ndarray, follower_tau_ext: np.ndarray) -> None:
        """Advance one step with the hand wrench (6,) and the follower's tau_ext_hat (7,)."""
        self.hand_wrench = hand_wrench
        if self._steps % NULLSPACE_PERIOD == 0:
            self._refresh_jacobian()
        self._steps += 1
        # tau_ext_hat is what the follower exerts on the scene; the operator must feel the
        # scene pushing back, hence the minus sign (in the kernel, with the posture spring).
        _leader_torques(
            self._nullspace,
            self.config.nullspace_stiffness,
            self._home,
            self._qpos,
            np.asarray(follower_tau_ext, dtype=float),
            self.config.feedback_gain,
            self._ctrl,
            self._qfrc,
            self.feedback_torque,
        )
        mujoco.mj_applyFT(
            self.model,
            self.data,
            hand_wrench[:3],
            hand_wrench[3:],
            self._site_xpos,
            self._hand,
            self._qfrc,
        )
        mujoco.mj_step(self.model, self.data)
