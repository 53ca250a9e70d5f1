"""How the scripted operator tells a press is complete: the felt click, with sight as backup.

A click gives way: after a sustained push the felt force falls while the pressed thing moves
on down. A push oscillating against a stiff stop also dips, but backing up, and touching down
on something preloaded spikes first: neither is a click. The operator judges from what it
feels through the leader (the reflected force) and what it watches move; it never reads the
simulator's contact force or the hidden parameters.
"""

from __future__ import annotations

from collections import deque
from enum import StrEnum
from operator import itemgetter

CLICK_FRACTION = 0.25
"""A felt drop of this fraction of the peak felt force (or the plan's ``click_drop``) is a click."""
CLICK_WINDOW = 20
"""Operator updates (0.2 s) over which it judges a felt drop."""
SUSTAINED_FRACTION = 0.8
"""The felt force a window before a click was at least this fraction of its peak."""
CLICK_GIVE = 0.001
"""m the watched point moves on down between the felt peak and the drop of a click."""
FELT_SMOOTHING = 0.33
"""Weight of a new felt reading in the operator's running impression (about 30 ms at 100 Hz)."""
VISION_BACKUP = 0.6
"""s the operator waits, seeing the task done but having felt no click, before it trusts sight."""


class Role(StrEnum):
    """Whose motion the operator is judging when it feels for the click."""

    TELEOPERATION = "teleoperation"
    """It drives the leader alone: a click is a felt drop while its own hand moves on down,
    and it trusts the feel (sight is the backup)."""
    CORRECTION = "correction"
    """It corrects a running policy (shared control). The policy carries the leader, so the
    hand moves with the policy's own push and back-off: it judges the give-way by the
    follower's tool it sees, which moves on down only when the part gives. And having taken
    over mid-press it trusts a felt click only once it sees the task done within
    ``VISION_BACKUP`` s: a drop may be the part slipping into place (a plug off the rim into
    the funnel), not the latch. A disturbed demonstration's operator judges the same way: the
    disturbance moves the follower against its hand, and slips the plug into the funnel."""


class ClickJudge:
    """Call :meth:`observe` at each operator update while pressing, then :meth:`complete`."""

    def __init__(self, click_drop: float, reaction: float, role: Role) -> None:
        self.click_drop = click_drop
        """N, the least felt drop taken for a click."""
        self.reaction = reaction
        """s from feeling the click to acting on it."""
        self.role = role
        self.reset()

    def reset(self) -> None:
        """Judge a new press: no click, no sight of completion remembered."""
        self._felt = 0.0
        self._recent: deque[tuple[float, float]] = deque(maxlen=CLICK_WINDOW)
        """(felt normal force N, watched height m) at each of the last updates."""
        self.click_time: float | None = None
        """s, when the current click was felt; None before one (or after one was dismissed)."""
        self._seen_time: float | None = None

    @property
    def remembered(self) -> int:
        """Updates in the judgement window (0 after :meth:`reset`)."""
        return len(self._recent)

    def observe(self, t: float, normal: float, height: float, settled: bool) -> float | None:
        """Take the felt normal force N and the watched height m at ``t`` s; ``settled`` False
        during the touch-down. Returns the peak felt force N when a click is felt now."""
        self._felt += FELT_SMOOTHING * (normal - self._felt)
        recent = self._recent
        recent.append((self._felt, height))
        peak, peak_height = max(recent, key=itemgetter(0))  # the first of equal peaks
        drop = max(self.click_drop, CLICK_FRACTION * peak)
        sustained = len(recent) == recent.maxlen and recent[0][0] >= SUSTAINED_FRACTION * peak
        gave_way = peak_height - height >= CLICK_GIVE
        felt_drop = self._felt < peak - drop
        if self.click_time is None and settled and sustained and gave_way and felt_drop:
            self.click_time = t
            return peak
        return None

    def complete(self, t: float, seen_done: bool) -> bool:
        """True once the click was felt and reacted to (correcting: and the task seen done),
        or the task has been seen done for ``VISION_BACKUP`` s without one."""
        if self.click_time is not None and t - self.click_time >= self.reaction:
            if self.role is Role.TELEOPERATION or seen_done:
                return True
            if t - self.click_time >= VISION_BACKUP:
                self.click_time = None  # felt, never seen done: not the click; press on
        if seen_done:
            self._seen_time = self._seen_time if self._seen_time is not None else t
            return t - self._seen_time >= VISION_BACKUP
        return False
