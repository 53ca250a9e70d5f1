"""A push-to-open (touch) latch: press the lid down past its catch, let go, and it pops open.

The lid slides along z (q = 0 closed, -``stroke`` on its bottom stop, +``pop`` open). Latched,
a spring resists the press, rising to ``latch_force`` at the catch, ``catch_travel`` above the
stop; past the catch the latch lets go within ``CATCH_WIDTH`` and the resistance falls (what a
person feels as the click). Released, the pop spring lifts the lid to its open stop as soon
as the hand lets it: the task is done only after letting go. All forces are joint forces the
monitor adds before every physics step (``TaskMonitor.apply``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

CATCH_WIDTH = 0.001
"""m over which the resistance falls as the catch lets go."""
HOLD_STIFFNESS = 20000.0
"""N/m, the latched catch holding the lid down at its closed position (q > 0)."""
RELEASED_FRACTION = 0.35
"""Resistance just past the catch, as a fraction of ``latch_force``."""


@dataclass(frozen=True)
class TouchLatch:
    stroke: float
    """m, the press travel from closed to the bottom stop."""
    pop: float
    """m the lid rises above closed when it opens."""
    catch_travel: float
    """m above the bottom stop where the catch lets go."""
    preload: float
    """N, the resistance at the top of the press."""
    latch_force: float
    """N, the resistance just before the catch lets go (hidden: the felt click)."""
    pop_force: float
    """N, the pop spring's push at the open stop."""

    @property
    def catch_depth(self) -> float:
        """m below closed where the catch lets go."""
        return self.stroke - self.catch_travel

    def latched_force(self, q: float) -> float:
        """N along +z on the lid at ``q`` while latched."""
        if q > 0.0:
            return self.preload - HOLD_STIFFNESS * q
        depth = -q
        stiffness = (self.latch_force - self.preload) / self.catch_depth
        if depth <= self.catch_depth:
            return self.preload + stiffness * depth
        s = min((depth - self.catch_depth) / CATCH_WIDTH, 1.0)
        s = s * s * (3.0 - 2.0 * s)
        return self.latch_force + (RELEASED_FRACTION - 1.0) * self.latch_force * s

    def released_force(self, q: float) -> float:
        """N along +z on the lid at ``q`` once released: the pop spring, weakest when open."""
        low = RELEASED_FRACTION * self.latch_force
        return self.pop_force + (low - self.pop_force) * (self.pop - q) / (self.pop + self.stroke)

    def add(self, parent: mujoco.MjsBody, name: str, pos: list[float]) -> mujoco.MjsBody:
        """The lid's body and slide joint; its geoms are the caller's."""
        body = parent.add_body(name=name, pos=pos)
        body.mass = 0.04
        body.inertia = [1e-5, 1e-5, 1e-5]
        body.explicitinertial = True
        joint = body.add_joint(
            name=name,
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0.0, 0.0, 1.0],
            range=[-self.stroke, self.pop],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        joint.damping = [4.0, 0.0, 0.0]
        joint.armature = 0.05  # a light lid on a stiff catch needs it to step stably at 1 kHz
        joint.frictionloss = 0.5
        joint.solref_limit = [0.002, 1.0]
        return body


class LatchState:
    """The latch's state in one episode, read and driven through the lid's joint."""

    def __init__(self, model: mujoco.MjModel, joint: str, latch: TouchLatch) -> None:
        j = model.joint(joint)
        self._qadr, self._vadr = int(model.jnt_qposadr[j.id]), int(model.jnt_dofadr[j.id])
        self.latch = latch
        self.released = False

    def q(self, data: mujoco.MjData) -> float:
        """m, the lid's position (0 closed, negative pressed, positive open)."""
        return float(np.asarray(data.qpos)[self._qadr])

    def apply(self, data: mujoco.MjData) -> None:
        q = self.q(data)
        if not self.released and -q >= self.latch.catch_depth + CATCH_WIDTH:
            self.released = True
        force = self.latch.released_force(q) if self.released else self.latch.latched_force(q)
        data.qfrc_applied[self._vadr] = force
