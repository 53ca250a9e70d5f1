"""How often the slow-fast policy refreshes the adapter's force window, apart from the policy
so that the command line reads the choices without loading torch."""

from __future__ import annotations

from enum import StrEnum


class ForceUpdate(StrEnum):
    TICK = "tick"
    """Every 30 Hz tick, the latest 50 readings: the paper's fast loop (the default)."""
    CHUNK = "chunk"
    """Once, at the chunk's start: within a chunk the correction runs open loop, as the
    refiner's does. A diagnostic of the fast loop, not the method."""
