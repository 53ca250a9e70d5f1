"""A study's trainings and trials run side by side, one process and one core each.

A second thread gives a training of these small models little
(``dataset.torch_threads.TRAIN_THREADS``) and a trial runs on one
(``dataset.torch_threads.ROLLOUT_THREADS``), so on a machine with two cores the adapter and
the refiner train at once, one thread each, and a method's trials start on the core a
finished training frees, while the other training goes on. Each piece of work runs in a
fresh (spawned) process, as soon as the work it needs is done and a core is free, in the
order given; its log lines go to this process's standard output. A failure is raised here
once every piece under way has stopped (a SIGINT reaches the whole process group: each
saves what it has).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace

from core.errors import ConfigError, Interrupted, VtbError
from dataset.torch_threads import TRAIN_THREADS, cores_available
from study.methods.entry import TrainJob


@dataclass(frozen=True)
class Work:
    """One piece of work: ``run(*args)`` once every piece named in ``needs`` is done.
    ``run`` must be a module-level function (a spawned process imports it by name)."""

    name: str
    run: Callable[..., None]
    args: tuple
    needs: tuple[str, ...] = ()


def print_line(line: str) -> None:
    print(line, flush=True)


def _call(run: Callable[..., None], args: tuple) -> tuple[str, int] | None:
    """None, or how the work stopped: (message, signum) for a signal, (message, 0) for a
    refusal. The errors travel as text: an exception whose constructor takes other arguments
    than it keeps would not unpickle in the parent."""
    os.environ["OMP_NUM_THREADS"] = str(TRAIN_THREADS)  # a core each: the trainers read it
    try:
        run(*args)
    except Interrupted as exc:
        return exc.detail, exc.signum
    except VtbError as exc:
        return str(exc), 0
    return None


def slots(count: int, cores: int | None = None) -> int:
    """How many of ``count`` one-core pieces run at once on ``cores`` (default: this
    process's)."""
    cores = cores_available() if cores is None else cores
    return max(1, min(count, cores // TRAIN_THREADS))


def _check(works: Sequence[Work]) -> None:
    names = [w.name for w in works]
    for i, work in enumerate(works):
        if work.name in names[:i]:
            raise ConfigError(f"work {work.name!r}: given twice")
        unknown = [n for n in work.needs if n not in names[:i]]
        if unknown:
            raise ConfigError(f"work {work.name!r}: needs {unknown} not given before it")


def run_side_by_side(works: Sequence[Work], width: int | None = None) -> None:
    """Run every piece, ``width`` at a time (default :func:`slots`); with one slot, one after
    the other in this process. A piece may need only pieces listed before it."""
    _check(works)
    width = slots(len(works)) if width is None else width
    if width < 2:
        for work in works:
            work.run(*work.args)
        return
    waiting, running, done = list(works), {}, set()
    stops: list[tuple[str, int]] = []
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=width, mp_context=context) as pool:
        while waiting or running:
            ready = [w for w in waiting if set(w.needs) <= done] if not stops else []
            for work in ready[: width - len(running)]:
                waiting.remove(work)
                running[pool.submit(_call, work.run, work.args)] = work
            if not running:
                break
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for future in finished:
                work = running.pop(future)
                stopped = future.result()  # a crash (not a VtbError) is raised here as it was
                if stopped is None:
                    done.add(work.name)
                else:
                    stops.append(stopped)
    for message, signum in stops:
        if signum:
            raise Interrupted(signum, message)
    if stops:
        raise VtbError(stops[0][0])


def train_side_by_side(
    jobs: Sequence[tuple[Callable[[TrainJob], None], TrainJob]], width: int | None = None
) -> None:
    """Run each ``train(job)`` side by side, unless a job has an executor (a Ray executor
    places its own work): then one after the other in this process."""
    if any(job.executor is not None for _, job in jobs):
        width = 1
    width = slots(len(jobs)) if width is None else width
    works = [
        Work(str(job.run), train, (replace(job, log=print_line) if width > 1 else job,))
        for train, job in jobs
    ]
    run_side_by_side(works, width)
