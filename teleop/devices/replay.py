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
from teleop.devices.input_records import (
    RECORD_HELP,
    RECOVER_HINT,
    InputFileKind,
    TimedInput,
    check_records,
    file_kind,
)

DEVICE_TOPIC = "/operator/device"
"""MCAP topic of the person's raw device input (JSON: ``t`` s plus :class:`DeviceInput`)."""
TIME_EPS = 1e-9
"""s: a record belongs to the poll at its time within this."""


@dataclass(frozen=True)
class RecordedInput:
    """A person's input for one episode and, from a recording, which episode it drove."""

    records: tuple[TimedInput, ...]
    task: str | None = None
    seed: int | None = None
    operator: str = "replay"
    kind: InputFileKind = InputFileKind.EVENT_FILE


def load_event_file(path: Path) -> RecordedInput:
    """JSON lines: ``{"t": s, "velocity": [6], "grip": 0..1, "events": ["keep", ...]}``."""
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise InputFileError(path, exc.strerror or str(exc)) from None
    except UnicodeDecodeError:
        raise InputFileError(
            path, f"binary, not an event file (JSON lines, {RECORD_HELP}) or an MCAP recording"
        ) from None
    payloads = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            payloads.append((f"line {n}", json.loads(line)))
        except json.JSONDecodeError as exc:
            raise InputFileError(
                path, f"line {n}: not JSON ({exc.msg}); an event file holds one record a line"
            ) from None
    return RecordedInput(check_records(path, payloads))


def load_recording(path: Path) -> RecordedInput:
    """The ``/operator/device`` messages and the episode's task and seed of a recording."""
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            data = [m.data for _, _, m in reader.iter_messages(topics=[DEVICE_TOPIC])]
            f.seek(0)
            meta = {r.name: r.metadata for r in make_reader(f).iter_metadata()}
    except OSError as exc:
        raise InputFileError(path, exc.strerror or str(exc)) from None
    except Exception:  # noqa: BLE001 - mcap raises its own types for a damaged file
        raise InputFileError(path, f"a damaged MCAP recording; {RECOVER_HINT}") from None
    if not data:
        raise InputFileError(path, f"no {DEVICE_TOPIC} messages: not recorded by a person")
    payloads = []
    for n, raw in enumerate(data, 1):
        try:
            payloads.append((f"{DEVICE_TOPIC} message {n}", json.loads(raw)))
        except ValueError:
            raise InputFileError(path, f"{DEVICE_TOPIC} message {n}: not JSON") from None
    start = meta.get("episode_start", {})
    seed = int(start["seed"]) if "seed" in start else None
    operator = json.loads(start.get("operator", "{}")).get("device", "replay")
    records = check_records(path, payloads)
    return RecordedInput(records, start.get("task"), seed, operator, InputFileKind.RECORDING)


def load_input(path: Path) -> RecordedInput:
    """A finished recording or an event file, told apart by the file's first bytes."""
    if not path.is_file():
        raise InputFileError(path, "no such file")
    if file_kind(path) is InputFileKind.RECORDING:
        return load_recording(path)
    return load_event_file(path)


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
