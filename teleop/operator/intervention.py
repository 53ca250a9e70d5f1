"""When the scripted operator steps in on a running policy: its judgement from what it knows.

It knows what a person riding on the leader knows: the visible completion cue, the contact
force it feels through the leader, where it sees the follower's tool, its own plan of the
task (from the visible placement) and the time. It never reads hidden parameters. Each
episode draws its own thresholds (how patient this operator is), so triggers vary by seed.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.operator.scripted import CONTACT_FELT

CUE_PROGRESS = 0.02
"""Visible cue gain that counts as progress."""


class Reason(StrEnum):
    """Why the operator stepped in."""

    STALLED = "stalled"
    """In contact, no visible progress for the operator's patience."""
    PRESSING = "pressing"
    """Pressing hard for a while without the task completing."""
    IDLE = "idle"
    """No contact and no progress for a long time: the policy hovers."""
    OFF_TARGET = "off_target"
    """Near contact height with the tool far off the visible target."""


@dataclass(frozen=True)
class TriggerStyle:
    """One operator's seeded thresholds."""

    stall_time: float
    """s in contact without cue progress before stepping in (1.5-3)."""
    press_time: float
    """s pressing above the plan's starting force without completion (2-4)."""
    idle_time: float
    """s without contact or progress before stepping in (6-10)."""
    off_target: float
    """m, horizontal distance of the seen tool from the target that is wrong near contact."""
    near_height: float
    """m above the plan's contact height within which the aim is judged."""
    max_duration: float
    """s, longest intervention after it felt the contact before it hands back regardless (5-8)."""
    handback_time: float
    """s over which the operator eases its correction out when it lets go (0.2-0.5)."""
    cooldown: float
    """s after a hand-back before it judges again (1-2)."""

    @staticmethod
    def draw(rng: np.random.Generator) -> TriggerStyle:
        return TriggerStyle(
            stall_time=float(rng.uniform(1.5, 3.0)),
            press_time=float(rng.uniform(2.0, 4.0)),
            idle_time=float(rng.uniform(6.0, 10.0)),
            off_target=float(rng.uniform(0.015, 0.03)),
            near_height=float(rng.uniform(0.02, 0.04)),
            max_duration=float(rng.uniform(5.0, 8.0)),
            handback_time=float(rng.uniform(0.2, 0.5)),
            cooldown=float(rng.uniform(1.0, 2.0)),
        )


class InterventionTrigger:
    """Call :meth:`observe` at the operator's 100 Hz while it rides passively."""

    def __init__(self, plan: OperatorPlan, style: TriggerStyle) -> None:
        self.plan = plan
        self.style = style
        self.reset(0.0)

    def reset(self, t: float) -> None:
        """Start judging afresh at ``t`` s (episode start, or after a hand-back)."""
        self._best_cue = -1.0
        self._progress_time = t
        self._contact_since: float | None = None
        self._press_since: float | None = None
        self._quiet_until = t

    def rearm(self, t: float) -> None:
        """After a hand-back: wait the cooldown, then judge again from scratch."""
        self.reset(t)
        self._quiet_until = t + self.style.cooldown

    def observe(
        self, t: float, cue: float, felt_normal: float, seen_tool: np.ndarray
    ) -> Reason | None:
        """The reason to step in now, or None. ``felt_normal`` N pushing into the surface,
        ``seen_tool`` (3,) m where the operator sees the follower's tool."""
        plan, style = self.plan, self.style
        if cue >= plan.done_cue:
            return None  # it sees the task done: nothing to correct
        if cue > self._best_cue + CUE_PROGRESS:
            self._best_cue, self._progress_time = cue, t
        in_contact = felt_normal > CONTACT_FELT
        if in_contact:
            self._contact_since = self._contact_since if self._contact_since is not None else t
        else:
            self._contact_since = None
        pressing = felt_normal > plan.force_start
        if pressing:
            self._press_since = self._press_since if self._press_since is not None else t
        else:
            self._press_since = None
        if t < self._quiet_until:
            return None
        still = t - max(self._progress_time, self._quiet_until)
        if self._contact_since is not None and min(still, t - self._contact_since) >= (
            style.stall_time
        ):
            return Reason.STALLED
        if self._press_since is not None and t - self._press_since >= style.press_time:
            return Reason.PRESSING
        if not in_contact and still >= style.idle_time:
            return Reason.IDLE
        near = seen_tool[2] < plan.contact_height + style.near_height
        if near and _distance_to_path(seen_tool[:2], plan.path_array()) > style.off_target:
            return Reason.OFF_TARGET
        return None


def _distance_to_path(point: np.ndarray, path: np.ndarray) -> float:
    """m from ``point`` (2,) to the polyline ``path`` (K, 2) (a single site when K is 1)."""
    if len(path) == 1:
        return float(np.linalg.norm(point - path[0]))
    best = np.inf
    for a, b in zip(path[:-1], path[1:], strict=True):
        ab = b - a
        s = float(np.clip(np.dot(point - a, ab) / max(float(np.dot(ab, ab)), 1e-12), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(point - (a + s * ab))))
    return best
