"""A person's device moves the hand target; the scripted operator's hand spring-damper couples
the hand to the leader, and the leader, bilaterally coupled, reflects the follower's contact.

So a contact shows as the leader lagging the hand, by the reflected force over the hand's
stiffness, as on a real force-reflecting leader. The device is polled every ``poll_period`` s
of simulated time; every poll is logged (the ``/operator/device`` topic) so a replay gives it
back at the same instants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from teleop.command_source import CommandSource, FollowerReadout, JointCommand, LeaderState
from teleop.devices.base import DeviceInput, EpisodeEvent, InputDevice
from teleop.devices.replay import TimedInput
from teleop.operator.felt_click import ClickJudge, Role
from teleop.operator.scripted import CLICK_SETTLE, CONTACT_FELT, hand_spring_wrench
from teleop.robot.leader import Leader
from teleop.robot.observer import wrench_from_torques


@dataclass(frozen=True)
class HandDriveConfig:
    """How device commands become hand motion, and how the force comes back."""

    max_speed: float = 0.06
    """m/s of the hand target at full command."""
    max_turn_rate: float = 0.5
    """rad/s of the hand target's orientation at full command."""
    reach: float = 0.15
    """m: the hand target stays within this of the leader's tool (a hand holds the handle);
    at the hand's 900 N/m that bounds its push at 135 N, past the reflex's 90 N."""
    poll_period: float = 0.01
    """s of simulated time between device polls (100 Hz, the scripted operator's rate)."""
    feedback_full_scale: float = 40.0
    """N of reflected force at which the force bar and rumble are full."""
    click_drop: float = 3.0
    """N, the least felt drop taken for a click (the gamepad's pulse)."""


def _rotation(axis_angle: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a rotation vector (3,), rad (Rodrigues)."""
    angle = float(np.linalg.norm(axis_angle))
    if angle < 1e-12:
        return np.eye(3)
    k = axis_angle / angle
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


class HandDriveSource(CommandSource):
    """Position forward, force back, with the person's device in place of the script."""

    def __init__(
        self,
        leader: Leader,
        device: InputDevice,
        gripper: float,
        config: HandDriveConfig | None = None,
        site: np.ndarray | None = None,
    ) -> None:
        self.leader = leader
        self.device = device
        self.config = config or HandDriveConfig()
        self.open_gripper = gripper
        """m per finger: the task's gripper opening, held at zero grip."""
        self.site = np.zeros(3) if site is None else np.asarray(site, dtype=float)
        """m (3,), the contact site as the person sees it (above it in x, y; its surface
        height in z): the status line shows the tool's way to it."""
        self.event: EpisodeEvent | None = None
        """The event that ended the episode, None while it runs."""
        self.felt = np.zeros(6)
        """N, Nm: the wrench the leader pushes back on the hand with (at the last poll)."""
        self.click = ClickJudge(self.config.click_drop, 0.0, Role.TELEOPERATION)
        self._log: list[TimedInput] = []
        self._input = DeviceInput()
        self._target = np.zeros(3)
        self._rotation = np.eye(3)
        self._next_poll = 0.0
        self._contact_start: float | None = None
        self._wrench = np.zeros(6)
        self._zeros = np.zeros(3)

    def reset(self, follower: FollowerReadout) -> None:
        self.leader.reset(np.asarray(follower.q[:7]))
        self._target = self.leader.tool_position.copy()
        self._rotation = self.leader.tool_rotation.copy()
        self._next_poll, self._contact_start, self.event = 0.0, None, None
        self._input = DeviceInput()
        self._log.clear()
        self.click.reset()

    @property
    def reflected_force(self) -> float:
        """N, the magnitude of the force the leader reflects onto the hand."""
        return float(np.linalg.norm(self.felt[:3]))

    def drain(self) -> list[TimedInput]:
        """The polls since the last call, oldest first."""
        out, self._log = self._log, []
        return out

    def _poll(self, t: float) -> None:
        cfg = self.config
        dt = cfg.poll_period
        self._next_poll = t + dt
        self._input = command = self.device.poll(t)
        self._log.append(TimedInput(t, command))
        for event in command.events:
            self.event = self.event or event
        v = np.clip(command.velocity, -1.0, 1.0)
        self._target = self._target + cfg.max_speed * dt * v[:3]
        offset = self._target - self.leader.tool_position
        distance = float(np.linalg.norm(offset))
        if distance > cfg.reach:  # the hand cannot leave the handle it holds
            self._target = self.leader.tool_position + offset * (cfg.reach / distance)
        self._rotation = _rotation(cfg.max_turn_rate * dt * v[3:]) @ self._rotation
        leader = self.leader
        self.felt = wrench_from_torques(leader.jacobian, leader.feedback_torque, 1e-6)
        normal = float(self.felt[2])
        if normal > CONTACT_FELT and self._contact_start is None:
            self._contact_start = t
        elif normal < 1.0:
            self._contact_start = None
        settled = self._contact_start is not None and t - self._contact_start > CLICK_SETTLE
        clicked = self.click.observe(t, normal, float(leader.tool_position[2]), settled)
        if clicked is not None:
            self.click.reset()  # the next press of the episode may click again
        fraction = min(self.reflected_force / cfg.feedback_full_scale, 1.0)
        self.device.feedback(fraction, clicked is not None)

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        t = follower.time
        if t + 1e-9 >= self._next_poll:
            self._poll(t)
        leader = self.leader
        cvel, root_com = leader.tool_velocity_terms
        hand_spring_wrench(
            t,
            self._zeros,
            self._zeros,
            self._zeros,
            self._target,
            self._rotation,
            leader.tool_position,
            leader.tool_rotation_flat,
            cvel,
            root_com,
            self._wrench,
        )
        leader.step(self._wrench, follower.tau_ext)
        grip = min(max(self._input.grip, 0.0), 1.0)
        return JointCommand(leader.q.copy(), self.open_gripper * (1.0 - grip))

    @property
    def finished(self) -> bool:
        return self.event is not None

    @property
    def phase(self) -> str:
        if self.event is not None:
            return self.event.value
        return "contact" if self.felt[2] > CONTACT_FELT else "free"

    def leader_state(self) -> LeaderState:
        return self.leader.state()
