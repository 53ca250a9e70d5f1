"""Replay a person's recorded device input through the same path: ``replay:FILE.mcap`` (the
``/operator/device`` topic of a recording) or an event file (JSON lines, the same payloads).

Each record carries the simulated time of the poll that produced it; a recording holds only
the polls whose command changed or that carried events, so a replay returns, at every poll,
exactly what the person's device returned then, and the episode comes out the same.
"""

from __future__ import annotations

import json
from bisect import bisect_right
from dataclasses import dataclass
from pathlib import Path

from core.errors import InputFileError
from teleop.devices.base import DeviceInput, InputDevice

DEVICE_TOPIC = "/operator/device"
"""MCAP topic of the person's raw device input (JSON: ``t`` s plus :class:`DeviceInput`)."""
TIME_EPS = 1e-9
"""s: a record belongs to the poll at its time within this."""


@dataclass(frozen=True)
class TimedInput:
    t: float
    """s of simulated time of the poll."""
    input: DeviceInput


@dataclass(frozen=True)
class RecordedInput:
    """A person's input for one episode and, from a recording, which episode it drove."""

    records: tuple[TimedInput, ...]
    task: str | None = None
    seed: int | None = None
    operator: str = "replay"


def _parse(path: Path, payloads: list[dict]) -> tuple[TimedInput, ...]:
    out = []
    try:
        for p in payloads:
            out.append(TimedInput(float(p["t"]), DeviceInput.from_record(p)))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(path, f"not a device-input record ({exc})") from None
    times = [r.t for r in out]
    if times != sorted(times):
        raise InputFileError(path, "device-input records are not in time order")
    return tuple(out)


def load_event_file(path: Path) -> RecordedInput:
    """JSON lines: ``{"t": s, "velocity": [6], "grip": 0..1, "events": ["keep", ...]}``."""
    try:
        lines = [line for line in path.read_text().splitlines() if line.strip()]
        payloads = [json.loads(line) for line in lines]
    except OSError as exc:
        raise InputFileError(path, exc.strerror or str(exc)) from None
    except json.JSONDecodeError as exc:
        raise InputFileError(path, f"bad JSON line ({exc})") from None
    return RecordedInput(_parse(path, payloads))


def load_recording(path: Path) -> RecordedInput:
    """The ``/operator/device`` messages and the episode's task and seed of a recording."""
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            payloads = [
                json.loads(m.data) for _, _, m in reader.iter_messages(topics=[DEVICE_TOPIC])
            ]
            f.seek(0)
            meta = {r.name: r.metadata for r in make_reader(f).iter_metadata()}
    except OSError as exc:
        raise InputFileError(path, exc.strerror or str(exc)) from None
    except Exception as exc:  # mcap raises its own types for a file that is not MCAP
        raise InputFileError(path, f"not a readable MCAP recording ({exc})") from None
    if not payloads:
        raise InputFileError(path, f"no {DEVICE_TOPIC} messages: not recorded by a person")
    start = meta.get("episode_start", {})
    seed = int(start["seed"]) if "seed" in start else None
    operator = json.loads(start.get("operator", "{}")).get("device", "replay")
    return RecordedInput(_parse(path, payloads), start.get("task"), seed, operator)


def load_input(path: Path) -> RecordedInput:
    """A recording (``.mcap``) or an event file (anything else)."""
    if not path.is_file():
        raise InputFileError(path, "no such file")
    return load_recording(path) if path.suffix == ".mcap" else load_event_file(path)


class ReplayDevice(InputDevice):
    """Returns the recorded input at each poll (holding the last one past the end); it drives
    one episode, after which it is :attr:`exhausted`."""

    name = "replay"

    def __init__(self, recorded: RecordedInput) -> None:
        self.recorded = recorded
        self._times = [r.t for r in recorded.records]
        self._last_event_t = -1.0
        self._used = False

    @property
    def exhausted(self) -> bool:
        return self._used

    def poll(self, t: float) -> DeviceInput:
        records = self.recorded.records
        k = bisect_right(self._times, t + TIME_EPS) - 1
        if k < 0:
            return DeviceInput()
        record = records[k]
        self._used = True
        if abs(record.t - t) <= TIME_EPS and record.t > self._last_event_t:
            self._last_event_t = record.t
            return record.input
        return DeviceInput(record.input.velocity, record.input.grip)

    def close(self) -> None:
        """Nothing to release."""

    def mapping(self) -> dict[str, str]:
        return {"replay": f"{len(self._times)} records of {self.recorded.operator}"}
