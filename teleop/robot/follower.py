"""The follower Panda: 1 kHz joint impedance, momentum observer, safety reflex and gripper."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pinocchio as pin
from numba import njit

from core.errors import SimulationError
from teleop.config import ARM_DOF, TeleopConfig
from teleop.robot.impedance import JointImpedance, clamp, rate_limited_torque
from teleop.robot.observer import MomentumObserver, momentum_update, wrench_map
from teleop.robot.panda_model import ARM_JOINTS, FINGER_JOINTS, TOOL_FRAME, PandaDynamics, ToolSpec
from teleop.robot.rigid_body import TreeModel, dynamics_terms
from teleop.robot.safety import SafetyReflex

_NOISE_BLOCK = 1000
WRENCH_MAP_PERIOD = 10
"""Steps between updates of the Jacobian-based wrench map (it changes slowly with q)."""

# Layout of the constant vector the compiled control step reads (one array: each argument of
# a numba call costs about 0.1 us, at 1 kHz). Slices of 7: arm stiffness K, damping D, torque
# limit, reflex joint bound; then the model's 9 joint dampings; then the scalars.
_K, _D, _LIMIT, _JOINT_BOUND, _MODEL_DAMPING = 0, 7, 14, 21, 28
_MAX_DELTA, _FINGER_KP, _FINGER_KD, _FINGER_MAX, _GAIN, _DT, _MAX_FORCE, _MAX_TORQUE = range(37, 45)


@njit(cache=True)
def _control_step(
    gains: np.ndarray,
    tree_floats: np.ndarray,
    tree_ints: np.ndarray,
    gravity: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    noise: np.ndarray,
    row: int,
    measured: np.ndarray,
    target: np.ndarray,
    gripper: float,
    previous: np.ndarray,
    p0: np.ndarray,
    integral: np.ndarray,
    residual: np.ndarray,
    wrench_map: np.ndarray,
    ctrl: np.ndarray,
    out: np.ndarray,
) -> bool:
    """One control step. With ``row`` >= 0 it first measures: ``measured`` (2, 9) = the true
    (qpos, qvel) + ``noise[row]`` (blocks, 2, 9); with -1 ``measured`` holds this step's
    reading already. Then the model's M qd, C^T qd, C qd + g and g at the measured joints
    (:func:`~teleop.robot.rigid_body.dynamics_terms`), impedance and finger torques into ``ctrl``,
    observer update, tau_ext and the wrench estimate. Writes ``out`` (22,) = [tau (9,), tau_ext
    (7,), wrench (6,)] in place (a returned array costs a microsecond to box) and returns
    whether a reflex bound was crossed."""
    if row >= 0:
        for i in range(9):
            measured[0, i] = qpos[i] + noise[row, 0, i]
            measured[1, i] = qvel[i] + noise[row, 1, i]
    q, qd = measured[0], measured[1]
    a = ARM_DOF
    momentum, coriolis_t_qd, nle, g = dynamics_terms(tree_floats, tree_ints, gravity, q, qd)
    tau, tau_ext, wrench = out[:9], out[9 : 9 + a], out[9 + a :]
    rate_limited_torque(
        gains[_K : _K + a],
        gains[_D : _D + a],
        gains[_LIMIT : _LIMIT + a],
        gains[_MAX_DELTA],
        previous,
        target,
        q,
        qd,
        nle,
        tau[:a],
    )
    kp, kd, cap = gains[_FINGER_KP], gains[_FINGER_KD], gains[_FINGER_MAX]
    for i in range(a, 9):
        tau[i] = clamp(kp * (gripper - q[i]) - kd * qd[i], -cap, cap) + nle[i]
    momentum_update(
        gains[_GAIN],
        gains[_MODEL_DAMPING : _MODEL_DAMPING + 9],
        gains[_DT],
        p0,
        integral,
        residual,
        momentum,
        coriolis_t_qd,
        g,
        qd,
        tau,
    )
    for i in range(a):
        tau_ext[i] = -residual[i]
    for r in range(6):
        s = 0.0
        for k in range(a):
            s += wrench_map[r, k] * tau_ext[k]
        wrench[r] = s
    force = math.sqrt(wrench[0] * wrench[0] + wrench[1] * wrench[1] + wrench[2] * wrench[2])
    torque = math.sqrt(wrench[3] * wrench[3] + wrench[4] * wrench[4] + wrench[5] * wrench[5])
    over = force > gains[_MAX_FORCE] or torque > gains[_MAX_TORQUE]
    for i in range(a):
        over = over or abs(tau_ext[i]) > gains[_JOINT_BOUND + i]
    for i in range(9):
        ctrl[i] = tau[i]
    return over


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
        self._tree = TreeModel.of(self.dynamics.model)
        self._tool_site = model.site(TOOL_FRAME).id
        self._rng = np.random.default_rng(seed)
        self._noise_index = _NOISE_BLOCK
        self._noise = np.zeros((_NOISE_BLOCK, 2, 9))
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
        # The kernel writes the reading and its outputs in place; these are views of them.
        self._measured = np.zeros((2, 9))
        self.q, self.qd = self._measured[0], self._measured[1]
        """Measured joints, rad (9,), and velocities, rad/s (9,): overwritten every step."""
        self._out = np.zeros(9 + ARM_DOF + 6)
        self.tau, self._tau_ext = self._out[:9], self._out[9 : 9 + ARM_DOF]
        self.wrench_ext = self._out[9 + ARM_DOF :]
        """Franka-sign estimated wrench at the tool point, base frame, [N, Nm] (6,);
        overwritten every step (copy it to keep it)."""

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
        self.q[:], self.qd[:] = q, 0.0
        self._out[:] = 0.0
        safety, imp, obs = self.config.safety, self.impedance, self.observer
        self._gains = np.concatenate(
            [
                imp.stiffness,
                imp.damping,
                imp.limit,
                np.asarray(safety.max_joint_torque, dtype=float),
                obs.joint_damping,
                [imp.max_delta, self._finger_kp, self._finger_kd, self._finger_max],
                [obs.gain, obs.dt, safety.max_force, safety.max_torque],
            ]
        )
        self._qpos, self._qvel = d.qpos[:9], d.qvel[:9]  # views: MjData never reallocates
        self._ctrl = d.ctrl[:9]

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def tau_ext(self) -> np.ndarray:
        """Franka-sign estimated external arm torques, Nm (7,); overwritten every step."""
        return self._tau_ext

    def command(self, q_des: np.ndarray, gripper: float) -> None:
        """Set the desired arm joints (7,) rad and the finger opening, m per finger (0..0.04)."""
        self.q_des = q_des
        self.gripper_command = min(max(float(gripper), 0.0), 0.04)

    def _noise_row(self) -> int:
        """This step's row of the sensor-noise block (blocks, 2, 9), drawn 1000 steps at once."""
        if self._noise_index >= _NOISE_BLOCK:
            noise = self.config.noise
            position = self._rng.normal(0.0, noise.position, (_NOISE_BLOCK, 9))
            velocity = self._rng.normal(0.0, noise.velocity, (_NOISE_BLOCK, 9))
            self._noise = np.stack([position, velocity], axis=1)
            self._noise_index = 0
        self._noise_index += 1
        return self._noise_index - 1

    def _measure(self) -> None:
        """Read the joints with sensor noise into :attr:`q` and :attr:`qd` (the kernel does
        this itself on the steps that need no measured reading beforehand)."""
        i = self._noise_row()
        np.add(self._qpos, self._noise[i, 0], out=self.q)
        np.add(self._qvel, self._noise[i, 1], out=self.qd)

    def step(self) -> None:
        """One control and physics step of ``dt`` seconds.

        One compiled call (:func:`_control_step`) evaluates the pinocchio model's dynamics
        terms at the measured joints and does the control law and the estimation; pinocchio
        itself gives the tool Jacobian of the wrench map at 100 Hz.
        """
        if self._step_count % WRENCH_MAP_PERIOD == 0:
            self._measure()  # the Jacobian needs this step's reading first
            row = -1
            jac = pin.computeFrameJacobian(
                self._pin_model,
                self._pin_data,
                self.q,
                self.dynamics.tool_frame,
                pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
            )
            self._wrench_map = wrench_map(
                jac[:, :ARM_DOF], self.config.observer.wrench_regularisation
            )
        else:
            row = self._noise_row()
        self._step_count += 1
        target = self.q_des if self._hold is None else self._hold
        obs = self.observer
        tree = self._tree
        over = _control_step(
            self._gains,
            tree.floats,
            tree.ints,
            tree.gravity,
            self._qpos,
            self._qvel,
            self._noise,
            row,
            self._measured,
            np.asarray(target, dtype=float),
            self.gripper_command,
            self.impedance.previous,
            obs.p0,
            obs.integral,
            obs.residual,
            self._wrench_map,
            self._ctrl,
            self._out,
        )
        # The kernel flags a crossed bound; the reflex itself judges and words the event.
        if (
            over
            and self._hold is None
            and self.reflex.check(self.time, self._tau_ext, self.wrench_ext)
        ):
            self._hold = self.q[:ARM_DOF].copy()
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
