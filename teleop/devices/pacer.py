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

    def start(self) -> None:
        """Simulated time 0 is now."""
        self._origin = self._started = self.clock()
        self.overruns, self._lost = 0, 0.0

    def wait(self, sim_time: float) -> None:
        """Return when the wall clock reaches ``sim_time`` s after the start."""
        due = self._origin + sim_time
        now = self.clock()
        late = now - due
        if late > self.tolerance:
            self.overruns += 1
            self._origin += late
            self._lost += late
            return
        if late < 0.0:
            self.sleep(-late)

    def error(self, sim_time: float) -> float:
        """Relative pacing error: (wall elapsed - simulated) / simulated, at ``sim_time``."""
        if sim_time <= 0.0:
            return 0.0
        return (self.clock() - self._started - sim_time) / sim_time
