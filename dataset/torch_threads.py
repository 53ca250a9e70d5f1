"""How many threads torch may use: the cores this process really has, shared by its workers.

torch's default is one thread per core of the machine, whatever the process's CPU affinity
(a container, ``taskset``, a batch scheduler) and however many sibling processes run beside
it. Oversubscribed, its OpenMP threads wait on each other: ``vtb train-backbone`` fell from
about 12 to about 1 step/s beside one busy process. Every command that runs torch calls
:func:`use_torch_threads` at its entry, and every worker process it starts does so with the
worker count. It lives in ``dataset/``, the lowest layer that runs torch (``vtb residuals``).
The other half of the cure is set by ``teleop`` before torch loads: ``OMP_WAIT_POLICY=PASSIVE``,
so that threads whose core is taken sleep at a barrier instead of spinning against it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

import torch

ROLLOUT_THREADS = 1
"""torch threads of a closed-loop rollout (evaluation, shared-control recording), whatever
the cores and the worker count. OpenMP's reductions round differently at different thread
counts, and a closed loop grows those last bits into a different trial: with it fixed, a
trial depends on its seed alone. A batch-1 chunk is about a millisecond on one thread."""


TRAIN_THREADS = 1
"""torch threads of a training that shares the cores with another training or trials (the
study's side-by-side schedule, ``study.methods.side_by_side``). These models are small
(0.3-1M parameters, 128-wide layers): alone on this 2-core machine a second thread gave the
adapter 1.23x and the embedded ACT 1.06x (bfloat16, ``benchmarks/train_step.py``), so two
trainings on one thread each do more than one on two, and with the other core busy two
threads fell far below one (``docs/performance.md``). A backbone training alone takes the
cores as one-thread processes instead (:func:`training_processes`)."""


def use_training_threads() -> int:
    """Set torch's threads for a training: the cores this process may use (one, as
    :data:`TRAIN_THREADS`, in a side-by-side schedule, which sets ``OMP_NUM_THREADS``)."""
    return use_torch_threads(1)


def cores_available() -> int:
    """CPU cores this process may run on: its affinity mask (not the machine's core count),
    and no more than ``OMP_NUM_THREADS`` when the user set it (two jobs sharing a machine)."""
    try:
        cores = max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # no affinity on this platform
        cores = max(1, os.cpu_count() or 1)
    asked = os.environ.get("OMP_NUM_THREADS", "").strip()
    return min(cores, int(asked)) if asked.isdigit() and int(asked) > 0 else cores


def threads_per_worker(workers: int | None = 1, cores: int | None = None) -> int:
    """max(1, cores // workers): each of ``workers`` processes sharing ``cores`` cores (default
    :func:`cores_available`) gets an equal whole share. ``workers`` None means one worker per
    core, as a Ray task that reserved one CPU of a node: 1 thread."""
    if workers is None:
        return 1
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    return max(1, (cores_available() if cores is None else cores) // workers)


def training_processes(device: str = "cpu") -> int:
    """Processes a training computes each batch's gradient on (``core.run.data_parallel``):
    one per core this process may use on the CPU (one in a side-by-side schedule), one
    elsewhere."""
    return cores_available() if device == "cpu" else 1


def use_torch_threads(workers: int | None = 1) -> int:
    """Set torch's intra-op thread count for one of ``workers`` processes; returns it."""
    threads = threads_per_worker(workers)
    torch.set_num_threads(threads)
    return threads


def use_rollout_threads() -> int:
    """Set :data:`ROLLOUT_THREADS` for a process that only runs rollouts; returns it."""
    torch.set_num_threads(ROLLOUT_THREADS)
    return ROLLOUT_THREADS


@contextmanager
def rollout_threads() -> Iterator[int]:
    """Run closed-loop rollouts on :data:`ROLLOUT_THREADS`; the count before is restored."""
    before = torch.get_num_threads()
    use_rollout_threads()
    try:
        yield ROLLOUT_THREADS
    finally:
        torch.set_num_threads(before)
