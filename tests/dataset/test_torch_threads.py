"""Torch's thread count: the cores the process may use, shared by its workers."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import torch

from dataset.torch_threads import ROLLOUT_THREADS, rollout_threads, threads_per_worker

_PROBE = """
import os, sys
os.sched_setaffinity(0, {cores})
import torch
from dataset.torch_threads import cores_available, use_torch_threads
for workers in (1, 2):
    chosen = use_torch_threads(workers)
    print(cores_available(), chosen, torch.get_num_threads())
"""


def test_n_workers_on_c_cores_get_c_over_n_threads_each() -> None:
    assert threads_per_worker(1, cores=8) == 8
    assert threads_per_worker(3, cores=8) == 2
    assert threads_per_worker(2, cores=2) == 1
    assert threads_per_worker(4, cores=2) == 1  # never below one
    assert threads_per_worker(None, cores=16) == 1  # a Ray task's one reserved CPU
    with pytest.raises(ValueError):
        threads_per_worker(0, cores=2)


def _probe(cores: set[int], omp: str | None = None) -> list[int]:
    """(cores available, threads chosen, torch's count) for 1 and then 2 workers."""
    env = {k: v for k, v in os.environ.items() if k != "OMP_NUM_THREADS"}
    if omp is not None:
        env["OMP_NUM_THREADS"] = omp
    code = _PROBE.format(cores=cores)
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    return [int(x) for x in done.stdout.split()]


def test_the_count_follows_the_affinity_not_the_machine() -> None:
    # one core allowed: one thread, whatever the machine has and however many workers
    assert _probe({0}) == [1, 1, 1, 1, 1, 1]
    every = os.sched_getaffinity(0)
    c, half = len(every), max(1, len(every) // 2)
    assert _probe(every) == [c, c, c, c, half, half]


def test_an_omp_num_threads_the_user_set_caps_the_count() -> None:
    every = os.sched_getaffinity(0)
    assert _probe(every, omp="1") == [1, 1, 1, 1, 1, 1]
    c = len(every)
    assert _probe(every, omp="junk")[:3] == [c, c, c]  # not a count: ignored


def test_rollouts_run_on_one_thread_and_restore_the_count() -> None:
    torch.set_num_threads(2)
    with rollout_threads() as threads:
        assert threads == ROLLOUT_THREADS == 1
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == 2
