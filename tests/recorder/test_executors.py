"""Recording under the process pool and under Ray: the same files, retries, reported failures.

One local Ray with 2 CPUs for the whole module."""

from __future__ import annotations

import os

import numpy as np
import pytest

from core.errors import ConfigError
from core.executors.base import JobsFailed
from core.executors.factory import make_executor
from core.executors.process_pool import ProcessExecutor
from core.executors.ray_tasks import RayExecutor, require_reachable
from recorder.reader import read_episode
from recorder.record import record_many
from recorder.writer import partial_path
from tests.recorder import flaky_jobs
from tests.recorder.helpers import SHORT

CHANNELS = ("time", "q", "qd", "tau", "q_des", "wrench_ext", "tau_ext", "contact_wrench")
CHANNELS += ("leader_q", "feedback_torque", "hand_wrench", "cue")


@pytest.fixture(scope="module")
def ray_executor():
    executor = RayExecutor(workers=2)
    executor.connect()
    yield executor
    executor.close()


def _record(out, executor, progress=None):
    return record_many(
        "pump_bottle",
        2,
        out,
        40,
        2,
        SHORT,
        lambda s: None,
        progress.append if progress is not None else (lambda dt: None),
        executor=executor,
    )


def test_same_seeds_give_the_same_files_under_either_executor(ray_executor, tmp_path) -> None:
    by_pool = _record(tmp_path / "pool", ProcessExecutor(2))
    progress: list[float] = []
    by_ray = _record(tmp_path / "ray", ray_executor, progress)
    assert [s.result.seed for s in by_ray] == [40, 41]
    for a, b in zip(by_pool, by_ray, strict=True):
        assert a.path.name == b.path.name and b.path.parent == tmp_path / "ray"
        ra, rb = read_episode(a.path, images=False), read_episode(b.path, images=False)
        assert ra.complete and rb.complete and ra.outcome == rb.outcome
        assert ra.header.hidden == rb.header.hidden
        for name in CHANNELS:
            assert np.array_equal(getattr(ra, name), getattr(rb, name)), name
    assert not np.array_equal(read_episode(by_ray[0].path, images=False).q, rb.q)  # two seeds
    assert not list((tmp_path / "ray").glob("*.partial"))
    assert sum(progress) == pytest.approx(sum(s.result.duration for s in by_ray))


@pytest.mark.parametrize("fails", [flaky_jobs.dies_once, flaky_jobs.raises_once])
def test_a_failed_task_is_retried_once_and_completes(ray_executor, tmp_path, fails) -> None:
    path = tmp_path / "pump_bottle_000050.mcap"
    marker = tmp_path / "first_attempt"
    job = (marker, ("pump_bottle", 50, path, SHORT, ()))
    [summary] = list(ray_executor.map_unordered(fails, [job]))
    assert marker.exists()  # it did fail once
    assert summary.path == path and read_episode(path, images=False).complete
    assert not partial_path(path).exists()  # the first attempt's half file was replaced


def test_a_task_that_always_fails_is_reported_and_leaves_no_complete_file(
    ray_executor, tmp_path
) -> None:
    path = tmp_path / "pump_bottle_000060.mcap"
    job = (tmp_path / "attempted", ("pump_bottle", 60, path, SHORT, ()))
    with pytest.raises(JobsFailed, match="seed 60.*fails by design"):
        list(ray_executor.map_unordered(flaky_jobs.always_fails, [job], label=lambda j: "seed 60"))
    assert not path.exists()
    assert [p.name for p in tmp_path.glob("*.mcap*")] == [partial_path(path).name]
    assert not read_episode(partial_path(path), images=False).complete


def test_training_without_a_gpu_in_the_cluster_runs_here(ray_executor) -> None:
    assert not ray_executor.has_gpus()
    assert ray_executor.run(os.getpid, gpus=1) == os.getpid()


def test_ray_address_needs_the_ray_executor_and_an_answer() -> None:
    with pytest.raises(ConfigError, match="--executor ray"):
        make_executor("process", 2, "auto")
    with pytest.raises(ConfigError, match="127.0.0.1:1: no Ray there"):
        require_reachable("127.0.0.1:1")  # refused at once; Ray itself would wait minutes
