"""Where episodes and trials run: a local process pool (the default) or Ray tasks.

One small abstraction for everything that fans out (``vtb record``, ``vtb eval``, the study):
``map_unordered(fn, jobs)`` yields ``fn(job)`` as each job finishes. ``fn`` and its jobs must
pickle (``fn`` a module-level function) and each job writes its own output where the driver
says; results come back to the driver. A job may run twice (Ray retries a failed or preempted
task once), so it must be safe to start again: the recorder's and the evaluation's jobs remove
the ``.partial`` file an earlier attempt left (the driver refused existing ones before any job
started) and write a new one, renamed only when it is complete.

This module holds the base class (which runs jobs here, one after the other); the process pool
is :mod:`core.executors.process_pool`, the Ray executor :mod:`core.executors.ray_tasks`
(imported only when asked for), and :mod:`core.executors.factory` picks one from the command
line.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from enum import StrEnum
from typing import Any, TypeVar

from core.errors import ConfigError, VtbError

J = TypeVar("J")
R = TypeVar("R")

RETRIES = 1
"""A failed or preempted Ray task is run once more, then reported."""


class ExecutorKind(StrEnum):
    PROCESS = "process"
    """A pool of spawned processes on this machine (the default)."""
    RAY = "ray"
    """Ray tasks: a local Ray, or an existing cluster (``--ray-address``)."""


class JobsFailed(VtbError):
    """Jobs that failed on every attempt; what they left is marked incomplete (``.partial``)."""

    def __init__(self, failures: Sequence[tuple[str, str]]) -> None:
        self.failures = list(failures)
        shown = "; ".join(f"{label}: {problem}" for label, problem in self.failures)
        super().__init__(
            f"{len(self.failures)} job(s) failed after {RETRIES} retry: {shown} "
            "(their files, if any, stay .partial)"
        )


class Executor:
    """Runs jobs; the base class runs them here, one after the other."""

    kind: ExecutorKind = ExecutorKind.PROCESS
    streams_progress = False
    """Whether :func:`report_progress` calls inside jobs reach ``on_progress`` while they run."""

    def __init__(self, workers: int = 1) -> None:
        if workers < 1:
            raise ConfigError(f"--workers must be at least 1, got {workers}")
        self.workers = workers

    def map_unordered(
        self,
        fn: Callable[[J], R],
        jobs: Sequence[J],
        *,
        setup: Callable[..., None] | None = None,
        setup_args: tuple = (),
        on_progress: Callable[[float], None] | None = None,
        label: Callable[[J], str] = repr,
    ) -> Iterator[R]:
        """Yield ``fn(job)`` for every job, in the order they finish. ``setup(*setup_args)``
        runs once in each process before its first job (to load a model once, not per job).
        ``label`` names a job in error reports."""
        if setup is not None:
            setup(*setup_args)
        for job in jobs:
            yield fn(job)

    def run(self, fn: Callable[..., R], *args: Any, gpus: int = 0, **kwargs: Any) -> R:
        """``fn(*args, **kwargs)`` once, where ``gpus`` GPUs are if the executor has them, else
        here (see :meth:`has_gpus`)."""
        return fn(*args, **kwargs)

    def has_gpus(self, gpus: int = 1) -> bool:
        """Whether :meth:`run` with ``gpus`` runs on GPUs of its own (a Ray cluster's)."""
        return False

    def close(self) -> None:
        """Release what the executor started."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_progress_queue: Any = None


def report_progress(value: float) -> None:
    """From inside a job: hand ``value`` to the driver's ``on_progress`` (dropped where the
    executor does not stream progress)."""
    if _progress_queue is not None:
        _progress_queue.put(value)


def set_progress_queue(queue: Any) -> None:
    """Where :func:`report_progress` sends values in this process (None: nowhere)."""
    global _progress_queue
    _progress_queue = queue
