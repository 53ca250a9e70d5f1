"""The robot's geoms in a compiled scene, to tell its contacts from the rest of the scene."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco


@dataclass(frozen=True)
class RobotGeoms:
    """Geom ids of the robot (arm, hand, fingers, tool), to tell robot contacts apart."""

    ids: frozenset[int] = field(default_factory=frozenset)

    @staticmethod
    def of(model: mujoco.MjModel) -> RobotGeoms:
        root = model.body("panda_link0").id
        bodies = {b for b in range(model.nbody) if _descends(model, b, root)}
        return RobotGeoms(
            frozenset(g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies)
        )


def _descends(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def touching(data: mujoco.MjData, robot: RobotGeoms, geoms: frozenset[int]) -> bool:
    """True if any robot geom is in contact with any of ``geoms``."""
    ids = robot.ids
    # One array of all the pairs: building a struct view per contact costs about 1 us each.
    for g1, g2 in data.contact.geom.tolist():
        if (g1 in geoms and g2 in ids) or (g2 in geoms and g1 in ids):
            return True
    return False
