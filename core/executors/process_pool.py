"""A pool of spawned processes on this machine: the default executor."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from core.executors.base import Executor, set_progress_queue

J = TypeVar("J")
R = TypeVar("R")


def _init_process(queue: Any, setup: Callable[..., None] | None, setup_args: tuple) -> None:
    set_progress_queue(queue)
    if setup is not None:
        setup(*setup_args)


class ProcessExecutor(Executor):
    """A pool of ``workers`` spawned processes (each makes its own GL context) per map. The
    recorder and the evaluation run one worker's jobs in their own process instead
    (:func:`core.executors.factory.runs_here`)."""

    streams_progress = True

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
        if not jobs:
            return
        ctx = mp.get_context("spawn")
        queue = ctx.Queue() if on_progress is not None else None

        def drain() -> None:
            while queue is not None and not queue.empty():
                on_progress(queue.get())  # type: ignore[misc]

        size = min(self.workers, len(jobs))
        with ctx.Pool(size, initializer=_init_process, initargs=(queue, setup, setup_args)) as pool:
            pending = pool.imap_unordered(fn, jobs)
            for _ in range(len(jobs)):
                while True:
                    try:
                        result = pending.next(timeout=0.2)
                        break
                    except mp.TimeoutError:
                        drain()
                drain()
                yield result
            drain()
