"""The two choices that define a residual target: its action space and the action it corrects
toward. Apart from the robot model (``dataset.residuals.spaces``), so that the command line lists
them without loading it."""

from __future__ import annotations

from enum import StrEnum


class Space(StrEnum):
    """The residual's space: joint actions with joint torques, or tool poses with the wrench."""

    JOINT = "joint"
    CARTESIAN = "cartesian"


class Target(StrEnum):
    """What the residual corrects toward: the recorded desired command or the executed state."""

    DESIRED = "desired"
    EXECUTED = "executed"
