"""How recordings are stamped: a wall-clock start plus simulation time.

Every message of a sample has log time, publish time and ``header.stamp`` equal to
``start_time_ns + round(t * 1e9)``, with ``t`` the simulation time in s from the episode's
start. ``start_time_ns`` is the wall clock (UTC) when recording began, rounded down to a whole
second, and is kept in the ``episode_start`` and ``episode`` metadata; so a viewer shows the
real date, the simulation time is ``log_time - start_time_ns`` exactly, and every channel is
the same from run to run except for that one offset. Setting ``SOURCE_DATE_EPOCH`` (seconds,
the reproducible-builds convention) fixes the start, which makes the files byte-identical.
"""

from __future__ import annotations

import os
import time

from core.errors import ConfigError

EPOCH_VARIABLE = "SOURCE_DATE_EPOCH"
NS = 1_000_000_000


def recording_start_ns() -> int:
    """UTC ns of the episode start: ``SOURCE_DATE_EPOCH`` if set, else now, whole seconds."""
    fixed = os.environ.get(EPOCH_VARIABLE)
    if fixed:
        try:
            return int(fixed) * NS
        except ValueError:
            raise ConfigError(f"{EPOCH_VARIABLE} must be whole seconds, got {fixed!r}") from None
    return time.time_ns() // NS * NS


def log_time_ns(start_time_ns: int, sim_time: float) -> int:
    """The log time of a sample taken at ``sim_time`` s of simulation."""
    return start_time_ns + int(round(sim_time * 1e9))
