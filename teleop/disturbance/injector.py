"""The disturbance injected between the operator's command and the follower, at 1 kHz.

Each family yields a tool-point offset (3,) m, gated by what the operator is doing (its phase:
approach, contact, regulate, ...). The sum becomes a joint offset by damped least squares on
pinocchio's tool Jacobian at the operator's desired joints (orientation held), which the
follower adds to the command it tracks. The operator sees and feels the result through the
follower and the leader, and corrects it; its own command stays the label.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from teleop.config import ARM_DOF
from teleop.disturbance.signals import BandLimitedNoise, EaseBackWindows, PulseTrain, min_jerk
from teleop.disturbance.spec import PRESS_CAP, DisturbanceSpec, Family
from teleop.disturbance.state import DisturbanceState
from teleop.robot.panda_model import PandaDynamics

RAMP_IN = 0.5
"""s over which the approach offset grows from 0 at the episode start."""
EASE_OUT = 1.0
"""s over which an offset eases to 0 once its family's phase is over."""
DAMPING = 1e-4
"""m^2, damped least squares regularisation (the arm is far from singular in these tasks)."""
APPROACH_PHASES = frozenset({"approach", "contact"})
"""Operator phases before the contact is felt (``teleop.operator.Phase`` values)."""
PRESS_PHASE = "regulate"
"""The operator presses (regulates a felt force)."""


class _Fade:
    """Holds the last value of a gated signal and eases it to 0 after the gate closes."""

    def __init__(self) -> None:
        self.last = np.zeros(3)
        self.closed_at: float | None = None

    def __call__(self, t: float, open_: bool, value: np.ndarray | None) -> np.ndarray:
        if open_ and value is not None:
            self.last, self.closed_at = value, None
            return value
        if self.closed_at is None:
            self.closed_at = t
        return self.last * (1.0 - min_jerk((t - self.closed_at) / EASE_OUT))


class Disturbance:
    """Seeded by ``rng`` (one stream of the episode's seed); one instance per episode."""

    def __init__(
        self,
        specs: tuple[DisturbanceSpec, ...],
        dynamics: PandaDynamics,
        rng: np.random.Generator,
    ) -> None:
        self.specs = specs
        self._model = dynamics.model
        self._data = dynamics.model.createData()  # its own: the follower's data stays untouched
        self._frame = dynamics.tool_frame
        by_family = {s.family: s.amplitude for s in specs}
        # Every family draws from the stream in the same order whether or not it is used, so
        # adding one family never changes another's signal.
        noise = BandLimitedNoise(by_family.get(Family.APPROACH, 1e-3), rng)
        pulses = PulseTrain(by_family.get(Family.CONTACT, 1e-3), rng)
        windows = EaseBackWindows(rng)
        self._noise = noise if Family.APPROACH in by_family else None
        self._pulses = pulses if Family.CONTACT in by_family else None
        self._windows = windows if Family.PRESS in by_family else None
        self._press_fraction = by_family.get(Family.PRESS, 0.0)
        self._fades = {family: _Fade() for family in Family}
        self._pressing_since: float | None = None
        self.offset = np.zeros(3)
        self.joints = np.zeros(ARM_DOF)
        self._q = np.zeros(self._model.nq)
        self._damping = DAMPING * np.eye(6)
        self._twist = np.zeros(6)
        """Tool-point offset and no rotation: the orientation is held."""

    def state(self) -> DisturbanceState:
        return DisturbanceState(self.offset.copy(), self.joints.copy())

    def _tool_z(self, q: np.ndarray) -> float:
        pin.framesForwardKinematics(self._model, self._data, q)
        return float(self._data.oMf[self._frame].translation[2])

    def step(self, t: float, phase: str, q_des: np.ndarray, q_measured: np.ndarray) -> np.ndarray:
        """The joint offset (7,) rad to add to ``q_des`` (7,) at time ``t`` s, given the
        operator's ``phase`` and the follower's measured joints (9,)."""
        pressing = phase == PRESS_PHASE
        if pressing and self._pressing_since is None:
            self._pressing_since = t
        offset = np.zeros(3)
        if self._noise is not None:
            before = phase in APPROACH_PHASES
            value = self._noise(t) * min_jerk(t / RAMP_IN) if before else None
            offset += self._fades[Family.APPROACH](t, before, value)
        if self._pulses is not None:
            value = self._pulses(t - self._pressing_since) if pressing else None
            offset += self._fades[Family.CONTACT](t, pressing, value)
        self._q[:] = q_measured
        if self._windows is not None:
            value = None
            if pressing:
                executed_z = self._tool_z(self._q)
                self._q[:ARM_DOF] = q_des
                depth = max(executed_z - self._tool_z(self._q), 0.0)  # how far it is pushing
                envelope = self._windows(t - self._pressing_since)
                ease = min(self._press_fraction * depth, PRESS_CAP) * envelope
                value = np.array([0.0, 0.0, ease])
            offset += self._fades[Family.PRESS](t, pressing, value)
        self.offset = offset
        if not offset.any():
            self.joints = np.zeros(ARM_DOF)
            return self.joints
        self._q[:ARM_DOF] = q_des
        jac = pin.computeFrameJacobian(
            self._model, self._data, self._q, self._frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )[:, :ARM_DOF]
        self._twist[:3] = offset
        self.joints = jac.T @ np.linalg.solve(jac @ jac.T + self._damping, self._twist)
        return self.joints
