"""Recording throughput under each executor: episodes per minute for the local process pool
and for Ray tasks on this machine (the aim, issue 14: Ray's overhead at most 10%), and a
scaling run on a local Ray with 1 and 2 workers.

Run: ``uv run python benchmarks/ray_throughput.py [--episodes N] [--limit S]``. Each run
records N pump_bottle episodes of S simulated seconds (both cameras at 224x224) into a
temporary folder with ``record_many``, the code ``vtb record`` runs. The steady rate counts
the episodes finished after the workers' first round, over the time since that round ended,
so starting the workers (spawned processes, Ray's worker processes) does not count; that
start, and starting Ray itself, are printed apart. The default takes a minute or two here;
with few episodes the steady rate rests on one or two rounds and is noisy.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import teleop  # noqa: F401  (first: headless GL)
from core.executors.base import Executor
from core.executors.process_pool import ProcessExecutor
from core.executors.ray_tasks import RayExecutor
from recorder.record import record_many
from teleop.config import TeleopConfig


def measure(
    executor: Executor, workers: int, episodes: int, config: TeleopConfig, out: Path
) -> tuple[float, float]:
    """(episodes per minute after the first round, seconds until the first round ended)."""
    finished: list[float] = []
    start = time.perf_counter()
    record_many(
        "pump_bottle",
        episodes,
        out,
        0,
        workers,
        config,
        lambda summary: finished.append(time.perf_counter()),
        lambda dt: None,
        executor=executor,
    )
    first = min(workers, episodes - 1)  # the episodes of the first round
    rate = (episodes - first) / (finished[-1] - finished[first - 1]) * 60.0
    return rate, finished[first - 1] - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=8, help="episodes per run (>= 3)")
    parser.add_argument("--limit", type=float, default=4.0, help="simulated s per episode")
    args = parser.parse_args()
    if args.episodes < 3:
        parser.error("--episodes must be at least 3 (two rounds after the first)")
    config = TeleopConfig(max_duration=args.limit)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        rate, first = measure(ProcessExecutor(2), 2, args.episodes, config, work / "pool")
        rows.append(("process", 2, rate, first, 0.0))
        for workers in (2, 1):
            with RayExecutor(workers) as ray:
                start = time.perf_counter()
                ray.connect()
                init = time.perf_counter() - start
                out = work / f"ray{workers}"
                rate, first = measure(ray, workers, args.episodes, config, out)
            rows.append(("ray", workers, rate, first, init))
    print(f"{args.episodes} episodes of {args.limit:.1f} s each per run")
    print("| executor | workers | episodes/min | first round (s) | Ray start (s) |")
    print("| --- | --- | --- | --- | --- |")
    for kind, workers, rate, first, init in rows:
        print(f"| {kind} | {workers} | {rate:.1f} | {first:.1f} | {init:.1f} |")
    pool, ray2, ray1 = (r[2] for r in rows)
    overhead = 100 * (1 - ray2 / pool)
    print(f"Ray / process pool (2 workers): {ray2 / pool:.2f} (overhead {overhead:.0f}%)")
    print(f"local Ray, 2 workers / 1 worker: {ray2 / ray1:.2f}x")


if __name__ == "__main__":
    main()
