"""A spring-loaded slide (pump head, socket contact shutter) with a stiff end stop."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco


@dataclass(frozen=True)
class SpringSlide:
    """Moves down along -z by up to ``stroke``; the spring pushes up with ``preload`` at the top
    and ``full_force`` at the bottom."""

    stroke: float
    """m."""
    preload: float
    """N at the top of the stroke."""
    full_force: float
    """N at the bottom of the stroke."""
    mass: float = 0.03
    """kg of the moving part."""

    @property
    def stiffness(self) -> float:
        """N/m."""
        return (self.full_force - self.preload) / self.stroke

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
