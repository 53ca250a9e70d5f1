"""A scripted, human-like operator that back-drives the leader through its hand.

It sees what a person sees (the task's visible placement and visible completion cue) and feels
the contact only through the leader: the reflected torque, mapped to a wrench at its hand. It
never reads the simulator's contact forces or the hidden contact parameters.
"""

from __future__ import annotations

import math
from enum import StrEnum

import numpy as np
from numba import njit

from teleop.operator.felt_click import ClickJudge, Role
from teleop.operator.plan import OperatorPlan
from teleop.robot.leader import Leader
from teleop.robot.observer import wrench_from_torques

HAND_STIFFNESS = 900.0
"""N/m, translational stiffness of the operator's grip on the leader."""
HAND_DAMPING = 90.0
"""N s/m."""
HAND_ROT_STIFFNESS = 25.0
"""Nm/rad."""
HAND_ROT_DAMPING = 1.2
"""Nm s/rad."""
CONTACT_FELT = 3.0
"""N, felt normal force at which the operator notices contact."""
VISUAL_GAIN = 3.0
"""1/s, how fast the operator steers the hand to correct the follower's tool position it sees."""
UPDATE_PERIOD = 0.01
"""s, the operator decides at 100 Hz; its hand is a spring-damper at the physics rate."""
HOLD_FRACTION = 0.6
"""After the click the operator holds with this fraction of the peak felt force."""
CLICK_SETTLE = 0.3
"""s after first contact during which a drop is taken for the touch-down settling, not a click."""


class Phase(StrEnum):
    APPROACH = "approach"
    CONTACT = "contact"
    REGULATE = "regulate"
    RELEASE = "release"
    RETREAT = "retreat"
    DONE = "done"


@njit(cache=True)
def hand_spring_wrench(
    t: float,
    tremor_amp: np.ndarray,
    tremor_omega: np.ndarray,
    tremor_phase: np.ndarray,
    target: np.ndarray,
    rotation: np.ndarray,
    position: np.ndarray,
    rotation_flat: np.ndarray,
    cvel: np.ndarray,
    root_com: np.ndarray,
    wrench: np.ndarray,
) -> None:
    """The hand's spring-damper wrench into ``wrench`` (6,), N and Nm: towards ``target`` (3,)
    plus tremor and the held ``rotation`` (3, 3), from the leader tool's position (3,), rotation
    (9,), row-major, and velocity terms (:attr:`Leader.tool_velocity_terms`). Compiled: it runs
    at 1 kHz, and writes in place because boxing a returned array costs a microsecond."""
    # The tool's [w, v], as mj_objectVelocity computes it (bitwise: the same operations).
    d0, d1, d2 = position[0] - root_com[0], position[1] - root_com[1], position[2] - root_com[2]
    velocity = np.empty(6)
    velocity[0], velocity[1], velocity[2] = cvel[0], cvel[1], cvel[2]
    velocity[3] = cvel[3] - (d1 * cvel[2] - d2 * cvel[1])
    velocity[4] = cvel[4] - (d2 * cvel[0] - d0 * cvel[2])
    velocity[5] = cvel[5] - (d0 * cvel[1] - d1 * cvel[0])
    for i in range(3):
        tremor = tremor_amp[i] * math.sin(tremor_omega[i] * t + tremor_phase[i])
        wrench[i] = HAND_STIFFNESS * (target[i] + tremor - position[i])
        wrench[i] -= HAND_DAMPING * velocity[3 + i]
    r = np.empty((3, 3))  # r = rotation @ current^T
    for i in range(3):
        for j in range(3):
            r[i, j] = (
                rotation[i, 0] * rotation_flat[3 * j]
                + rotation[i, 1] * rotation_flat[3 * j + 1]
                + rotation[i, 2] * rotation_flat[3 * j + 2]
            )
    axis = (0.5 * (r[2, 1] - r[1, 2]), 0.5 * (r[0, 2] - r[2, 0]), 0.5 * (r[1, 0] - r[0, 1]))
    for i in range(3):
        wrench[3 + i] = HAND_ROT_STIFFNESS * axis[i] - HAND_ROT_DAMPING * velocity[i]


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


class ScriptedOperator:
    """Phases: approach -> contact (descend until felt) -> regulate (aim a felt force, raise it
    until the press is felt complete, or the visible cue is met; follow the path) -> release ->
    retreat -> done."""

    def __init__(
        self, plan: OperatorPlan, rng: np.random.Generator, role: Role = Role.TELEOPERATION
    ) -> None:
        self.plan = plan
        self.phase = Phase.APPROACH
        self._approach_time = rng.uniform(1.3, 1.9)
        self._descend_speed = rng.uniform(0.03, 0.045)
        self._retreat_time = rng.uniform(0.8, 1.2)
        self._aim_offset = rng.normal(0.0, 0.0008, 2)
        self._tremor_amp = rng.uniform(0.1e-3, 0.3e-3, 3)
        self._tremor_omega = 2 * np.pi * rng.uniform(7.0, 11.0, 3)
        self._tremor_phase = rng.uniform(0.0, 2 * np.pi, 3)
        self._force_jitter = rng.uniform(-1.0, 1.0)
        self._force_gain = 0.005  # m/(N s): how fast the hand sinks per newton of force error
        reaction = rng.uniform(0.08, 0.2)  # s from feeling the click to acting on it
        self.click = ClickJudge(plan.click_drop, reaction, role)
        self.felt = np.zeros(6)
        """N, Nm: the wrench the operator feels at its hand (what the leader pushes back with)."""
        self.force_aim = 0.0
        self._path = plan.path_array()
        self._segments: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        """(path, its segments, their lengths), cached for :meth:`_along_path`."""
        self._path_s = 0.0
        self._passes = 1
        self._phase_start = 0.0
        self._cue_time: float | None = None
        self._max_time: float | None = None
        self._next_update = 0.0
        self._target = np.zeros(3)
        self._start = np.zeros(3)
        self._rotation = np.eye(3)
        self._wrench = np.zeros(6)

    def reset(self, leader: Leader, start: Phase = Phase.APPROACH) -> None:
        """Hold the leader where it is; ``start`` CONTACT skips the approach (the hand is
        already above the contact site: a takeover)."""
        if start not in (Phase.APPROACH, Phase.CONTACT):
            raise ValueError(f"an operator starts at approach or contact, not {start}")
        self._start = leader.tool_position.copy()
        self._target = self._start.copy()
        self._rotation = leader.tool_rotation.copy()
        self.phase, self._phase_start, self._next_update = start, 0.0, 0.0
        # A second takeover starts its press afresh: no click, cue or give-up carried over.
        self.click.reset()
        self.force_aim = 0.0
        self._cue_time = self._max_time = None
        self._path, self._path_s, self._passes = self.plan.path_array(), 0.0, 1

    @property
    def finished(self) -> bool:
        return self.phase is Phase.DONE

    def _enter(self, phase: Phase, t: float) -> None:
        self.phase, self._phase_start = phase, t

    def due(self, t: float) -> bool:
        """True when the operator decides again (every ``UPDATE_PERIOD``)."""
        return t + 1e-9 >= self._next_update

    def update(self, t: float, leader: Leader, cue: float, seen_tool: np.ndarray) -> None:
        """Decide at 100 Hz: ``cue`` is the visible completion (0..1) of the task and
        ``seen_tool`` (3,) m where the operator sees the follower's tool."""
        self._next_update = t + UPDATE_PERIOD
        dt = UPDATE_PERIOD
        plan = self.plan
        self.felt = wrench_from_torques(leader.jacobian, leader.feedback_torque, 1e-6)
        normal = float(self.felt[2])
        above = np.array(plan.above, dtype=float)  # plus the aim offset in x, y (np.r_: 6 us)
        above[:2] += self._aim_offset
        elapsed = t - self._phase_start
        if self.phase is Phase.APPROACH:
            s = _min_jerk(elapsed / self._approach_time)
            self._target = self._start + s * (above - self._start)
            if elapsed >= self._approach_time + 0.3:
                self._enter(Phase.CONTACT, t)
        elif self.phase is Phase.CONTACT:
            near = self._target[2] < plan.contact_height + 0.025
            self._target[2] -= (0.012 if near else self._descend_speed) * dt  # slow when close
            self._correct_xy(dt, above[:2], seen_tool)
            if normal > CONTACT_FELT:
                self.force_aim = plan.force_start + self._force_jitter
                self._enter(Phase.REGULATE, t)
            elif self._target[2] < plan.contact_height - 0.06:  # nothing there: give up
                self._enter(Phase.RELEASE, t)
        elif self.phase is Phase.REGULATE:
            self._regulate(t, dt, normal, cue, seen_tool, leader)
        elif self.phase is Phase.RELEASE:
            self._target[2] += 0.1 * dt
            self._correct_xy(dt, self._path[-1] + self._aim_offset, seen_tool)
            if normal < 1.0 and elapsed > 0.2:
                self._start = self._target.copy()
                self._enter(Phase.RETREAT, t)
        elif self.phase is Phase.RETREAT:
            s = _min_jerk(elapsed / self._retreat_time)
            goal = np.array([self._start[0], self._start[1], plan.above[2]])
            self._target = self._start + s * (goal - self._start)
            if elapsed >= self._retreat_time + 0.3:
                self._enter(Phase.DONE, t)

    def _correct_xy(self, dt: float, aim: np.ndarray, seen_tool: np.ndarray) -> None:
        # A person watches the follower's tool and steers the hand to keep it on the aim point.
        self._target[:2] += VISUAL_GAIN * (aim - seen_tool[:2]) * dt

    def _regulate(
        self,
        t: float,
        dt: float,
        normal: float,
        cue: float,
        seen_tool: np.ndarray,
        leader: Leader,
    ) -> None:
        plan = self.plan
        error = self.force_aim - normal
        self._target[2] -= min(max(self._force_gain * error, -0.08), 0.08) * dt
        done = cue >= plan.done_cue
        if len(self._path) > 1:
            settled = t - self._phase_start > 0.4 and abs(error) < 0.3 * self.force_aim
            if settled:
                self._path_s += plan.speed * dt
            xy, at_end = self._along_path(self._path_s)
            self._correct_xy(dt, xy + self._aim_offset, seen_tool)
            if at_end:
                if not done and self._passes < plan.passes:
                    self._passes += 1
                    self._path = self._path[::-1].copy()
                    self._path_s = 0.0
                    self.force_aim = min(self.force_aim + plan.force_step, plan.force_max)
                else:
                    self._enter(Phase.RELEASE, t)
            return
        self._correct_xy(dt, self._path[0] + self._aim_offset, seen_tool)
        if plan.felt_done:
            done = self._felt_complete(t, normal, done, leader, seen_tool)
        if not done:
            self.force_aim = min(self.force_aim + plan.force_rate * dt, plan.force_max)
            if self.force_aim >= plan.force_max:
                self._max_time = self._max_time if self._max_time is not None else t
                if t - self._max_time > 2.0:  # pushed as hard as it dares: give up
                    self._enter(Phase.RELEASE, t)
        else:
            self._cue_time = self._cue_time if self._cue_time is not None else t
            if t - self._cue_time >= plan.hold:
                self._enter(Phase.RELEASE, t)

    def _felt_complete(
        self, t: float, normal: float, seen_done: bool, leader: Leader, seen_tool: np.ndarray
    ) -> bool:
        """True once the operator has felt the click and reacted, or has seen the task done
        for a while without feeling one (:class:`ClickJudge`)."""
        watched = leader.tool_position if self.click.role is Role.TELEOPERATION else seen_tool
        settled = t - self._phase_start > CLICK_SETTLE
        peak = self.click.observe(t, normal, float(watched[2]), settled)
        if peak is not None:
            # The press gave way: a person stops pushing, easing to a hold that keeps it down
            # instead of lunging after it (the hand spring would carry the leader on).
            self.force_aim = HOLD_FRACTION * peak
            self._target[2] = leader.tool_position[2] - self.force_aim / HAND_STIFFNESS
        return self.click.complete(t, seen_done)

    def _along_path(self, s: float) -> tuple[np.ndarray, bool]:
        if self._segments is None or self._segments[0] is not self._path:
            seg = np.diff(self._path, axis=0)  # once per pass, not at 100 Hz
            self._segments = (self._path, seg, np.linalg.norm(seg, axis=1))
        _, seg, lengths = self._segments
        for start, d, length in zip(self._path[:-1], seg, lengths, strict=True):
            if s <= length:
                return start + d * (s / max(length, 1e-9)), False
            s -= length
        return self._path[-1].copy(), True

    def hand_wrench(self, t: float, leader: Leader) -> np.ndarray:
        """The hand's spring-damper wrench on the leader's tool point (6,), N and Nm; one
        buffer, overwritten by the next call."""
        cvel, root_com = leader.tool_velocity_terms
        hand_spring_wrench(
            t,
            self._tremor_amp,
            self._tremor_omega,
            self._tremor_phase,
            np.asarray(self._target, dtype=float),
            self._rotation,
            leader.tool_position,
            leader.tool_rotation_flat,
            cvel,
            root_com,
            self._wrench,
        )
        return self._wrench
