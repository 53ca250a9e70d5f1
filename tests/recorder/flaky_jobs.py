"""Test-only jobs that fail on purpose, for the executors' retry (Ray imports them by name).

Each takes ``(marker, job)``: ``marker`` a file in the test's folder recording that a first
attempt happened, ``job`` a :func:`recorder.record.record_job` job.
"""

from __future__ import annotations

import os
from pathlib import Path

from recorder.record import record_episode, record_job
from recorder.writer import partial_path
from teleop.session import Episode


def dies_once(job: tuple[Path, tuple]) -> object:
    """First attempt: leaves half a file and the worker process dies (a preempted node)."""
    marker, record = job
    if not marker.exists():
        marker.touch()
        partial_path(record[2]).write_bytes(b"half an episode")
        os._exit(1)
    return record_job(record)


def raises_once(job: tuple[Path, tuple]) -> object:
    """First attempt: leaves half a file and raises."""
    marker, record = job
    if not marker.exists():
        marker.touch()
        partial_path(record[2]).write_bytes(b"half an episode")
        raise RuntimeError("the first attempt fails by design")
    return record_job(record)


def always_fails(job: tuple[Path, tuple]) -> object:
    """Every attempt records a real episode and raises half a second into it."""
    marker, (task, seed, path, config, disturb) = job
    marker.touch()
    partial_path(path).unlink(missing_ok=True)  # as record_job does on a retry

    def fail(t: float) -> None:
        if t > 0.5:
            raise RuntimeError("fails by design")

    with Episode(task, seed, config, disturb=disturb) as episode:
        return record_episode(episode, path, on_sample=fail)
