"""What a scripted operator intends to do in a task, built from visible information only."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OperatorPlan:
    """Approach, make contact, regulate the felt force (pressing or wiping), retreat."""

    above: tuple[float, float, float]
    """m, tool point above the contact site, where the approach ends."""
    contact_height: float
    """m, the nominal height of the contact surface as the operator sees it."""
    path: tuple[tuple[float, float], ...]
    """m, xy points the tool follows while in contact; one point for a press."""
    force_start: float
    """N, felt force aimed for on first contact."""
    force_rate: float
    """N/s, how fast the aimed force rises while the visible cue is not reached (0: hold)."""
    force_max: float
    """N, the operator never aims higher."""
    done_cue: float
    """The visible completion (0..1) at which the operator is satisfied (by sight)."""
    felt_done: bool = False
    """A press ends when the operator feels it complete (the click or snap: the felt force
    drops while it pushes); sight is then only the backup."""
    click_drop: float = 3.0
    """N, the least felt drop the operator takes for the click (also 25% of the peak)."""
    hold: float = 0.4
    """s, keep the force after the cue is reached."""
    speed: float = 0.05
    """m/s along the path."""
    gripper: float = 0.0
    """m per finger, the gripper command held throughout."""
    passes: int = 1
    """Times the operator may go over the path (it adds ``force_step`` after a failed pass)."""
    force_step: float = 0.0
    """N added to the aimed force for each further pass."""

    def path_array(self) -> np.ndarray:
        return np.asarray(self.path, dtype=float).reshape(-1, 2)
