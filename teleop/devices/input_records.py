"""A person's recorded device input, checked like any other input: every record of an event
file or of a recording's ``/operator/device`` stream, and what kind of file was given.

A record is ``{"t": s, "velocity": [6 values in -1..1], "grip": 0..1, "events": [...]}`` with
times finite, 0 or more and increasing. A replay drives one episode, which ends at its first
keep, discard or stop: an event after that would never be played, so it is refused, not
dropped (plain records after it are the polls up to the sample where the episode ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

import numpy as np

from core.errors import InputFileError
from core.partial import PARTIAL_SUFFIX
from teleop.devices.base import DeviceInput, EpisodeEvent

MCAP_MAGIC = b"\x89MCAP0\r\n"
"""The 8 bytes an MCAP file starts and, once finished, ends with."""
RECORD_HELP = '{"t": s, "velocity": [6 values in -1..1], "grip": 0..1, "events": [...]}'
EVENTS_HELP = ", ".join(e.value for e in EpisodeEvent)
RECOVER_HINT = "rewrite it with `vtb recover FILE -o NEW.mcap` and replay NEW.mcap"


@dataclass(frozen=True)
class TimedInput:
    t: float
    """s of simulated time of the poll."""
    input: DeviceInput


class InputFileKind(StrEnum):
    RECORDING = "recording"
    """A finished MCAP recording."""
    EVENT_FILE = "event file"
    """JSON lines of records."""


def file_kind(path: Path) -> InputFileKind:
    """What ``path`` holds, from its bytes: a finished recording or an event file; an
    unfinished or cut recording is refused with what to do."""
    try:
        with open(path, "rb") as f:
            head = f.read(len(MCAP_MAGIC))
            f.seek(max(0, path.stat().st_size - len(MCAP_MAGIC)))
            tail = f.read()
    except OSError as exc:
        raise InputFileError(path, exc.strerror or str(exc)) from None
    if head != MCAP_MAGIC:
        if path.suffix == ".mcap" or path.name.endswith(PARTIAL_SUFFIX):
            raise InputFileError(path, "not an MCAP recording (it does not start as one)")
        return InputFileKind.EVENT_FILE
    if path.name.endswith(PARTIAL_SUFFIX):
        raise InputFileError(path, f"an unfinished recording (.partial); {RECOVER_HINT}")
    if tail != MCAP_MAGIC or path.stat().st_size < 2 * len(MCAP_MAGIC):
        raise InputFileError(path, f"a recording cut short (no MCAP footer); {RECOVER_HINT}")
    return InputFileKind.RECORDING


def _bad(path: Path, where: str, problem: str) -> InputFileError:
    return InputFileError(path, f"{where}: {problem}; a record is {RECORD_HELP}")


def check_record(path: Path, where: str, payload: object, previous_t: float) -> TimedInput:
    """One record, checked; ``where`` names it in a message (``line 3``, ``message 3``) and
    ``previous_t`` (s, -inf for the first) is the time it must follow."""
    if not isinstance(payload, dict):
        raise _bad(path, where, f"not a JSON object but {type(payload).__name__}")
    missing = [k for k in ("t", "velocity", "grip") if k not in payload]
    if missing:
        raise _bad(path, where, f"no {', '.join(missing)}")
    t, velocity, grip = payload["t"], payload["velocity"], payload["grip"]
    events = payload.get("events", [])
    if not _number(t) or not math.isfinite(t) or t < 0:
        raise _bad(path, where, f"t must be a finite time of 0 s or more, got {t!r}")
    if t <= previous_t:
        raise _bad(path, where, f"t {t!r} does not follow the previous record's {previous_t!r}")
    if not isinstance(velocity, list) or len(velocity) != 6 or not all(map(_number, velocity)):
        raise _bad(path, where, f"velocity must be 6 numbers, got {velocity!r}")
    if not all(math.isfinite(v) and -1.0 <= v <= 1.0 for v in velocity):
        raise _bad(path, where, f"velocity must be finite, in -1..1 (full scale), got {velocity}")
    if not _number(grip) or not 0.0 <= grip <= 1.0:
        raise _bad(path, where, f"grip must be in 0..1, got {grip!r}")
    if not isinstance(events, list) or not all(isinstance(e, str) for e in events):
        raise _bad(path, where, f"events must be a list of names, got {events!r}")
    unknown = [e for e in events if e not in {k.value for k in EpisodeEvent}]
    if unknown:
        raise InputFileError(path, f"{where}: unknown event {unknown[0]!r}; known: {EVENTS_HELP}")
    device_input = DeviceInput(
        np.asarray(velocity, dtype=float), float(grip), tuple(EpisodeEvent(e) for e in events)
    )
    return TimedInput(float(t), device_input)


def _number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_records(path: Path, payloads: list[tuple[str, object]]) -> tuple[TimedInput, ...]:
    """Every record in order, and nothing after the event that ends the episode."""
    if not payloads:
        raise InputFileError(path, f"no device-input records; a record is {RECORD_HELP}")
    out: list[TimedInput] = []
    ended: tuple[str, EpisodeEvent] | None = None
    for where, payload in payloads:
        record = check_record(path, where, payload, out[-1].t if out else -math.inf)
        if ended is not None and record.input.events:
            raise InputFileError(
                path,
                f"{where}: {record.input.events[0].value} follows the {ended[1].value} at "
                f"{ended[0]} that ends the episode, so it would never be played (a replay "
                "drives one episode: one file per episode)",
            )
        out.append(record)
        if ended is not None:
            continue
        first_end = next(iter(record.input.events), None)
        if first_end is not None:
            other = [e for e in record.input.events if e is not first_end]
            if other:
                extra = other[0].value
                raise InputFileError(
                    path,
                    f"{where}: {extra} after {first_end.value} in one record; the first ends "
                    "the episode, so the rest would never be played",
                )
            ended = (where, first_end)
    return tuple(out)


def ends_episode(records: tuple[TimedInput, ...]) -> bool:
    """Whether the input ends its episode itself (keep, discard or stop)."""
    return any(r.input.events for r in records)
