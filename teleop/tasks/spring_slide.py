"""A spring-loaded slide (pump head, socket contact shutter) with a click and a stiff end stop."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class SpringSlide:
    """Moves down along -z by up to ``stroke``. The spring pushes up with ``preload`` at the
    top, rising to ``peak_force`` at ``stroke - click_travel``; there it clicks (a snap-through
    or a latch giving way): within ``CLICK_WIDTH`` the resistance falls to
    ``release_fraction * peak_force`` and stays there down to the end stop. A person pressing
    it feels the peak, the drop and then the stop."""

    stroke: float
    """m."""
    preload: float
    """N at the top of the stroke."""
    peak_force: float
    """N, the resistance just before the click."""
    click_travel: float
    """m of travel left between the click and the end stop (0: no click, a plain spring)."""
    release_fraction: float = 0.35
    """Resistance after the click, as a fraction of ``peak_force``."""
    mass: float = 0.03
    """kg of the moving part."""

    CLICK_WIDTH = 0.001
    """m over which the resistance falls at the click."""

    @property
    def click_depth(self) -> float:
        """m below the top where the click happens."""
        return self.stroke - self.click_travel

    @property
    def stiffness(self) -> float:
        """N/m of the spring before the click."""
        return (self.peak_force - self.preload) / self.click_depth

    def add(self, parent: mujoco.MjsBody, name: str, pos: list[float]) -> mujoco.MjsBody:
        """Add the moving body with its slide joint (q = 0 at the top, -stroke at the bottom)."""
        body = parent.add_body(name=name, pos=pos)
        body.mass = self.mass
        body.inertia = [1e-5, 1e-5, 1e-5]
        body.explicitinertial = True
        joint = body.add_joint(
            name=name,
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0.0, 0.0, 1.0],
            range=[-self.stroke, 0.0],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        joint.stiffness = [self.stiffness, 0.0, 0.0]
        joint.springref = self.preload / self.stiffness  # spring at rest above the top stop
        joint.damping = [3.0, 0.0, 0.0]
        joint.armature = 0.05  # without it the head overshoots its stop by centimetres
        joint.frictionloss = 0.5
        joint.solref_limit = [0.002, 1.0]
        return body

    def resistance(self, depth: float) -> float:
        """N, the upward force of the slide at ``depth`` m below the top (the profile)."""
        linear = self.preload + self.stiffness * depth
        if self.click_travel <= 0.0 or depth <= self.click_depth:
            return linear
        s = min((depth - self.click_depth) / self.CLICK_WIDTH, 1.0)
        s = s * s * (3.0 - 2.0 * s)
        peak, low = self.peak_force, self.release_fraction * self.peak_force
        return peak + (low - peak) * s

    def click_force(self, q: float) -> float:
        """Generalised force (N, along +z) to add to the joint at position ``q`` so that the
        joint spring's linear force becomes :meth:`resistance`; 0 before the click."""
        depth = -q
        if self.click_travel <= 0.0 or depth <= self.click_depth:
            return 0.0
        return self.resistance(depth) - (self.preload + self.stiffness * depth)


class SlideClick:
    """Applies a slide's click to the simulation before every step (``TaskMonitor.apply``)."""

    def __init__(self, model: mujoco.MjModel, joint: str, slide: SpringSlide) -> None:
        j = model.joint(joint)
        self._qadr, self._vadr = int(model.jnt_qposadr[j.id]), int(model.jnt_dofadr[j.id])
        self.slide = slide
        self._click_q = -slide.click_depth if slide.click_travel > 0.0 else -math.inf
        """Joint position where the click starts: above it the added force is 0."""
        self._data: mujoco.MjData | None = None

    def _views(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        # Views of the one MjData this runs on, made once: each attribute access builds one.
        if data is not self._data:
            self._data, self._qpos, self._qfrc = data, data.qpos, data.qfrc_applied
        return self._qpos, self._qfrc

    def apply(self, data: mujoco.MjData) -> None:
        qpos, qfrc = self._views(data)
        q = float(qpos[self._qadr])
        qfrc[self._vadr] = 0.0 if q >= self._click_q else self.slide.click_force(q)

    def depth(self, data: mujoco.MjData) -> float:
        """m below the top."""
        return min(max(-float(self._views(data)[0][self._qadr]), 0.0), self.slide.stroke)
