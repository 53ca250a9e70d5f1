"""The follower Panda: 1 kHz joint impedance, momentum observer, safety reflex and gripper."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from teleop.config import ARM_DOF, TeleopConfig
from teleop.errors import SimulationError
from teleop.impedance import JointImpedance
from teleop.observer import MomentumObserver, wrench_map
from teleop.panda_model import ARM_JOINTS, FINGER_JOINTS, TOOL_FRAME, PandaDynamics, ToolSpec
from teleop.safety import SafetyReflex

_NOISE_BLOCK = 1000
WRENCH_MAP_PERIOD = 10
"""Steps between updates of the Jacobian-based wrench map (it changes slowly with q)."""
_LOWER = np.tril_indices(9, -1)


class Follower:
    """Drives the robot joints of a scene model (the first 9 joints) with torque commands.

    Per step it measures the joints with noise, computes M, C, g with pinocchio, commands the
    impedance torque, updates the observer and the wrench estimate, checks the reflex and
    advances MuJoCo by one step.
    """

    def __init__(
        self, model: mujoco.MjModel, tool: ToolSpec, config: TeleopConfig, seed: int
    ) -> None:
        names = [model.joint(i).name for i in range(9)]
        if names != [*ARM_JOINTS, *FINGER_JOINTS]:
            raise SimulationError(f"scene model must start with the Panda joints, got {names}")
        self.model = model
        self.data = mujoco.MjData(model)
        self.config = config
        self.dt = model.opt.timestep
        self.dynamics = PandaDynamics(tool)
        self._pin_model, self._pin_data = self.dynamics.model, self.dynamics.data
        self._tool_site = model.site(TOOL_FRAME).id
        self._rng = np.random.default_rng(seed)
        self._noise_index = _NOISE_BLOCK
        self.reflex = SafetyReflex(config.safety)
        self.observer = MomentumObserver(config.observer, self.dynamics.damping, self.dt)
        self.impedance: JointImpedance | None = None
        grip = config.gripper
        self._finger_kp, self._finger_kd, self._finger_max = (
            grip.stiffness,
            grip.damping,
            grip.force_limit,
        )
        self.q_des = np.zeros(ARM_DOF)
        self.gripper_command = 0.0
        self._hold: np.ndarray | None = None
        self.q = np.zeros(9)
        self.qd = np.zeros(9)
        self.tau = np.zeros(9)
        self.wrench_ext = np.zeros(6)
        """Franka-sign estimated wrench at the tool point, base frame, [N, Nm] (6,)."""

    def reset(self, q_home: np.ndarray, gripper: float) -> None:
        """Put the arm at rest at ``q_home`` (7,) rad with fingers at ``gripper`` m each."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[:ARM_DOF] = q_home
        d.qpos[ARM_DOF:9] = gripper
        mujoco.mj_forward(self.model, d)
        self.q_des = np.array(q_home, dtype=float)
        self.gripper_command = gripper
        q = d.qpos[:9].copy()
        mass = self.dynamics.mass_matrix(q)
        if self.impedance is None:
            self.impedance = JointImpedance(self.config.impedance, np.diag(mass)[:ARM_DOF], self.dt)
        self.impedance.reset(self.dynamics.gravity(q)[:ARM_DOF])
        self.observer.reset(mass, np.zeros(9))
        self.reflex = SafetyReflex(self.config.safety)
        self._hold = None
        self._step_count = 0
        self._wrench_map = np.zeros((6, ARM_DOF))
        self.q, self.qd = q, np.zeros(9)
        self.tau = np.zeros(9)
        self.wrench_ext = np.zeros(6)

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def tau_ext(self) -> np.ndarray:
        """Franka-sign estimated external arm torques, Nm (7,)."""
        return self.observer.tau_ext

    def command(self, q_des: np.ndarray, gripper: float) -> None:
        """Set the desired arm joints (7,) rad and the finger opening, m per finger (0..0.04)."""
        self.q_des = q_des
        self.gripper_command = min(max(float(gripper), 0.0), 0.04)

    def _measure(self) -> None:
        if self._noise_index >= _NOISE_BLOCK:
            noise = self.config.noise
            self._q_noise = self._rng.normal(0.0, noise.position, (_NOISE_BLOCK, 9))
            self._v_noise = self._rng.normal(0.0, noise.velocity, (_NOISE_BLOCK, 9))
            self._noise_index = 0
        i = self._noise_index
        self._noise_index += 1
        self.q = self.data.qpos[:9] + self._q_noise[i]
        self.qd = self.data.qvel[:9] + self._v_noise[i]

    def step(self) -> None:
        """One control and physics step of ``dt`` seconds."""
        self._measure()
        q, qd, pm, pd = self.q, self.qd, self._pin_model, self._pin_data
        mass = pin.crba(pm, pd, q)
        mass[_LOWER] = mass.T[_LOWER]  # pinocchio fills the upper triangle only
        coriolis = pin.computeCoriolisMatrix(pm, pd, q, qd)
        gravity = pin.computeGeneralizedGravity(pm, pd, q)
        nle = coriolis @ qd + gravity
        target = self.q_des if self._hold is None else self._hold
        tau = np.empty(9)
        tau[:ARM_DOF] = self.impedance.torque(target, q[:ARM_DOF], qd[:ARM_DOF], nle[:ARM_DOF])
        finger = (
            self._finger_kp * (self.gripper_command - q[ARM_DOF:]) - self._finger_kd * qd[ARM_DOF:]
        )
        lim = self._finger_max
        tau[ARM_DOF:] = np.minimum(np.maximum(finger, -lim), lim) + nle[ARM_DOF:]
        self.observer.update(mass, coriolis, gravity, qd, tau)
        if self._step_count % WRENCH_MAP_PERIOD == 0:
            jac = pin.computeFrameJacobian(
                pm, pd, q, self.dynamics.tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
            self._wrench_map = wrench_map(
                jac[:, :ARM_DOF], self.config.observer.wrench_regularisation
            )
        self._step_count += 1
        tau_ext = self.observer.tau_ext
        self.wrench_ext = self._wrench_map @ tau_ext
        if self._hold is None and self.reflex.check(self.time, tau_ext, self.wrench_ext):
            self._hold = q[:ARM_DOF].copy()
        self.tau = tau
        self.data.ctrl[:9] = tau
        mujoco.mj_step(self.model, self.data)

    def check_finite(self) -> None:
        """Raise :class:`SimulationError` if the physics state diverged."""
        if not (np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all()):
            raise SimulationError(f"follower state is not finite at t={self.time:.3f} s")

    def measured_torque(self) -> np.ndarray:
        """Joint torque sensor reading, Nm (9,): the applied torque plus sensor noise."""
        return self.data.actuator_force[:9] + self._rng.normal(0.0, self.config.noise.torque, 9)

    def tool_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool position (3,) m and rotation (3, 3) for arm joints ``q`` (7,) (fingers ignored)."""
        return self.dynamics.tool_pose(np.concatenate([q, self.q[ARM_DOF:]]))
