"""The checks every episode read makes on the whole file, whichever topics it decodes: the
channels a recording must hold and their schemas, every channel's log times (order, gaps,
rate), and each per-sample channel on every sample of the grid."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import InputFileError
from recorder.mcap_records import McapContents
from recorder.ros2_types import SPEC_BY_TOPIC, TOPICS, Topic

SAMPLE_RATE = 30.0
"""Hz, the recorded sample rate."""
RATE_TOLERANCE = 0.05
GAP_FACTOR = 1.5
"""A step longer than this many sample periods is a gap."""


@dataclass(frozen=True)
class Timeline:
    """One topic's messages in file order: log times (ns) and, when decoded, payloads."""

    times: np.ndarray
    payloads: list[object] | None


def check_channels(path: Path, contents: McapContents) -> None:
    if contents.damage and not contents.channels:
        raise InputFileError(path, f"damaged before its first complete chunk ({contents.damage})")
    present = {c.topic: contents.schemas.get(c.schema_id) for c in contents.channels.values()}
    missing = [s.topic.value for s in TOPICS if s.required and s.topic.value not in present]
    if missing:
        raise InputFileError(path, f"missing channels: {', '.join(missing)}")
    for topic, schema in present.items():
        spec = SPEC_BY_TOPIC.get(topic)
        if spec is None:
            continue
        name = schema.name if schema is not None else "(none)"
        if name != spec.schema:
            raise InputFileError(path, f"channel {topic} has schema {name}, expected {spec.schema}")


def sample_grid(
    path: Path, timelines: dict[str, Timeline], complete: bool, origin: int
) -> np.ndarray:
    """The sample log times (ns): those of the joint states, checked for order, gaps, rate.
    ``origin`` (ns) is the log time of simulation time 0, for the messages."""
    for topic, line in timelines.items():
        steps = np.diff(line.times)
        if np.any(steps <= 0):
            k = int(np.argmax(steps <= 0)) + 1
            raise InputFileError(
                path, f"non-monotonic times on {topic} at t={(line.times[k] - origin) / 1e9:.3f} s"
            )
    grid = timelines[Topic.JOINT_STATES.value].times
    if not complete:  # a cut file may end mid-sample: keep the samples every channel reached
        for spec in TOPICS:
            line = timelines.get(spec.topic.value)
            if spec.per_sample and line is not None and len(line.times):
                grid = grid[grid <= line.times[-1]]
    if len(grid) == 0:
        raise InputFileError(path, "no samples")
    if len(grid) > 1:
        steps = np.diff(grid) / 1e9
        period = 1.0 / SAMPLE_RATE
        if np.any(steps > GAP_FACTOR * period):
            k = int(np.argmax(steps > GAP_FACTOR * period))
            raise InputFileError(
                path,
                f"gap of {steps[k]:.3f} s at t={(grid[k] - origin) / 1e9:.3f} s on the sample grid",
            )
        rate = 1.0 / float(np.median(steps))
        if abs(rate - SAMPLE_RATE) > RATE_TOLERANCE * SAMPLE_RATE:
            raise InputFileError(path, f"sample rate {rate:.1f} Hz, expected {SAMPLE_RATE:g} Hz")
    return grid


def sample_indices(
    path: Path, topic: str, line: Timeline, grid: np.ndarray, origin: int
) -> np.ndarray:
    """Where each grid time sits in ``line`` (its times are increasing); every one must."""
    k = np.minimum(np.searchsorted(line.times, grid), max(len(line.times) - 1, 0))
    found = line.times[k] == grid if len(line.times) else np.zeros(len(grid), dtype=bool)
    if not found.all():
        first = grid[int(np.argmin(found))]
        raise InputFileError(
            path,
            f"{topic} has {int(found.sum())} of {len(grid)} samples "
            f"(first missing at t={(first - origin) / 1e9:.3f} s)",
        )
    return k
