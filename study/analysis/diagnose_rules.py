"""What each task tolerates and asks for, for ``vtb diagnose``: one typed rule per task.

A rule says where the tool should first touch (from the task's *visible* parameters), how far
from there it may land and still succeed, and which *hidden* parameter is the force the task
needs. The hidden parameters are read by the analysis only, from a recording's header; no policy
ever sees them. Geometry comes from the task modules' own constants wherever they name it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from teleop.registry import Registry
from teleop.tasks import clean_whiteboard, flip_rocker_switch, insert_plug

PUMP_HEAD_HALF_WIDTH = 0.028
"""m, half side of the pump head's square top (the ``pump_head`` box in
``teleop/tasks/pump_bottle.py``, which names no constant for it; a test checks the model)."""


@dataclass(frozen=True)
class TaskRule:
    """Per-task knowledge for classifying a trial."""

    task: str
    target: tuple[str, str]
    """Names of the visible parameters holding the target's x and y, m (base frame)."""
    tolerance: float
    """m, the largest horizontal distance of the tool point from the aim point at first contact
    from which the task can still be done."""
    requirement: str
    """Name of the hidden parameter that is the force the task needs, N."""
    over_force_ratio: float
    """A peak pushing force above this multiple of the requirement is over-force: beyond the
    most the scripted operator ever asks for (its plan's ``force_max`` against the smallest
    requirement)."""
    aim_offset: tuple[float, float] = (0.0, 0.0)
    """m, where the tool should touch relative to the visible target, along x and y."""

    def aim(self, visible: dict[str, float]) -> np.ndarray:
        """(2,) m: the point the tool should first touch, from visible parameters only."""
        return np.array([visible[self.target[0]], visible[self.target[1]]]) + self.aim_offset


_RULES = (
    # Any point of the head's top presses the spring slide.
    TaskRule(
        task="pump_bottle",
        target=("bottle_x", "bottle_y"),
        tolerance=PUMP_HEAD_HALF_WIDTH,
        requirement="full_force",
        over_force_ratio=2.0,  # operator at most 60 N, full stroke from 28 N
    ),
    # The plug enters the socket only within the opening's clearance (8 mm each side).
    TaskRule(
        task="insert_plug",
        target=("socket_x", "socket_y"),
        tolerance=insert_plug.HOLE_HALF - insert_plug.PLUG_HALF[0],
        requirement="seat_force",
        over_force_ratio=2.5,  # operator at most 70 N, latch from 30 N
    ),
    # The wipe moves across the board: any first touch from which the eraser pad overlaps the
    # marked area counts (the operator lands 1 cm before its edge, 10 cm from the centre).
    TaskRule(
        task="clean_whiteboard",
        target=("board_x", "board_y"),
        tolerance=math.hypot(
            clean_whiteboard.INK_CELLS[0] * clean_whiteboard.CELL / 2
            + clean_whiteboard.ERASER_HALF[0],
            clean_whiteboard.INK_CELLS[1] * clean_whiteboard.CELL / 2
            + clean_whiteboard.ERASER_HALF[1],
        ),
        requirement="ink_force",
        # Operator at most 32 N estimated, which falls about 25% short of the truth while
        # wiping; ink from 8 N.
        over_force_ratio=6.0,
    ),
    # Press the raised side at the lever arm; from there to the rocker's edge is the margin
    # (closer to the hinge needs more force, past the edge misses it).
    TaskRule(
        task="flip_rocker_switch",
        target=("switch_x", "switch_y"),
        aim_offset=(flip_rocker_switch.ARM * math.cos(flip_rocker_switch.THROW), 0.0),
        tolerance=(flip_rocker_switch.ROCKER_HALF[0] - flip_rocker_switch.ARM)
        * math.cos(flip_rocker_switch.THROW),
        requirement="trigger_force",
        over_force_ratio=4.0,  # operator at most 18 N, trigger from 5 N
    ),
)

RULES: Registry[TaskRule] = Registry("task with diagnosis rules")
for _rule in _RULES:
    RULES.register(_rule.task, lambda r=_rule: r)


def rule_for(task: str) -> TaskRule:
    """The task's rule; raises UnknownNameError listing the tasks that have one."""
    return RULES.create(task)
