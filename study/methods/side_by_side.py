"""A study's trainings run side by side, one process and one torch thread each.

A training of these small models gains nothing from a second thread
(``dataset.torch_threads.TRAIN_THREADS``), so on a machine with two cores the adapter and the
refiner, which both train on the residuals and on nothing the other writes, take one core
each instead of running one after the other. Each runs in a fresh (spawned) process; its log
lines go to this process's standard output. The first failure is raised here once every
training has stopped (a SIGINT reaches the whole process group: each saves its checkpoint).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, wait
from dataclasses import replace

from core.errors import Interrupted, VtbError
from dataset.torch_threads import TRAIN_THREADS, cores_available
from study.methods.entry import TrainJob


def _print(line: str) -> None:
    print(line, flush=True)


def _run(train: Callable[[TrainJob], None], job: TrainJob) -> tuple[str, int] | None:
    """None, or how the training stopped: ("interrupted", signum) or (message, 0). The
    errors travel as text: an exception whose constructor takes other arguments than it
    keeps would not unpickle in the parent."""
    try:
        train(job)
    except Interrupted as exc:
        return str(exc), exc.signum
    except VtbError as exc:
        return str(exc), 0
    return None


def slots(count: int, cores: int | None = None) -> int:
    """How many of ``count`` trainings run at once on ``cores`` (default: this process's)."""
    cores = cores_available() if cores is None else cores
    return max(1, min(count, cores // TRAIN_THREADS))


def train_side_by_side(
    jobs: Sequence[tuple[Callable[[TrainJob], None], TrainJob]], width: int | None = None
) -> None:
    """Run each ``train(job)``; ``width`` at a time (default :func:`slots`) where no job has
    an executor (a Ray executor places its own work), else one after the other in this
    process. ``train`` must be a module-level function (a spawned process imports it)."""
    width = slots(len(jobs)) if width is None else width
    if width < 2 or any(job.executor is not None for _, job in jobs):
        for train, job in jobs:
            train(job)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=width, mp_context=context) as pool:
        futures = [pool.submit(_run, train, replace(job, log=_print)) for train, job in jobs]
        wait(futures)  # every one finishes (or saves its checkpoint) before this raises
    for future in futures:
        stopped = future.result()  # a crash (not a VtbError) is raised here as it was
        if stopped is not None:
            message, signum = stopped
            if signum:
                raise Interrupted(signum, message)
            raise VtbError(message)
