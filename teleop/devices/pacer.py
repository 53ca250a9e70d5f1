"""Pace the simulation to the wall clock when a person drives.

The 1 kHz loop runs several times faster than real time, so after each 30 Hz sample the pacer
sleeps until the wall clock reaches the sample's simulated time. A sample that arrives later
than ``tolerance`` s behind it is an overrun: counted, and the lag is not made up by running
fast afterwards (a person would feel the jump), so the schedule restarts from that sample.
"""

from __future__ import annotations

import time
from collections.abc import Callable


class WallClockPacer:
    """``clock`` (s, monotonic) and ``sleep`` (s) are injectable: tests drive a fake clock."""

    def __init__(
        self,
        tolerance: float = 1.0 / 30.0,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.tolerance = tolerance
        """s a sample may be late before it counts as an overrun (one sample period)."""
        self.clock = clock
        self.sleep = sleep
        self.overruns = 0
        self._origin = 0.0
        """Wall time s at which simulated time 0 would have been, on the current schedule."""
        self._started = 0.0
        self._lost = 0.0
        """s of wall time lost to overruns (the schedule shifted by them)."""
        self._last = (0.0, 0.0)
        """(simulated s, wall s since the start) when the last wait returned."""

    def start(self) -> None:
        """Simulated time 0 is now."""
        self._origin = self._started = self.clock()
        self.overruns, self._lost, self._last = 0, 0.0, (0.0, 0.0)

    def wait(self, sim_time: float) -> None:
        """Return when the wall clock reaches ``sim_time`` s after the start."""
        due = self._origin + sim_time
        now = self.clock()
        late = now - due
        if late > self.tolerance:
            self.overruns += 1
            self._origin += late
            self._lost += late
        elif late < 0.0:
            self.sleep(-late)
        self._last = (sim_time, self.clock() - self._started)

    @property
    def lost(self) -> float:
        """s of wall time the overruns added."""
        return self._lost

    @property
    def error(self) -> float:
        """Relative pacing error at the last wait: (wall elapsed - simulated) / simulated."""
        sim, wall = self._last
        return (wall - sim) / sim if sim > 0.0 else 0.0
