"""Recording throughput: sim seconds per wall second and MB/s written, one episode per task,
against the simulation-only loop (the same episode, cameras rendered, nothing written)
measured in the same run. The recorder may add at most 20% on top of the simulation.

Run: ``uv run python benchmarks/record_speed.py [--tasks ...] [--seed S] [--repeat N]``; with
``--repeat`` each time is the best of N alternating runs (a shared machine is noisy). Beside
the wall-clock figures it prints recording speed in process CPU time (one core: everything runs
on the calling thread), which other work on a busy machine disturbs far less.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

from recorder.record import record_episode  # noqa: E402
from teleop.session import Episode  # noqa: E402
from teleop.tasks.registry import TASKS  # noqa: E402


def simulate(task: str, seed: int) -> tuple[float, float, float]:
    """(sim seconds, wall seconds, CPU seconds) of the episode without writing."""
    with Episode(task, seed) as episode:
        start, cpu = time.perf_counter(), time.process_time()
        result = episode.run()
        return result.duration, time.perf_counter() - start, time.process_time() - cpu


def record(task: str, seed: int, folder: Path) -> tuple[float, float, float, float]:
    """(sim seconds, wall seconds, CPU seconds, MB written) of the recorded episode."""
    folder.mkdir(parents=True, exist_ok=True)
    with Episode(task, seed) as episode:
        start, cpu = time.perf_counter(), time.process_time()
        summary = record_episode(episode, folder / f"{task}.mcap")
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return summary.result.duration, wall, cpu, summary.path.stat().st_size / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", choices=TASKS.names(), default=TASKS.names())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=1, help="best of N runs of each")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat must be at least 1, got {args.repeat}")
    if args.seed < 0:
        parser.error(f"--seed must be 0 or more, got {args.seed}")
    print(
        f"{'task':<20} {'sim x RT':>9} {'record x RT':>12} {'MB/s':>7} {'record/sim':>11}"
        f" {'record x RT (CPU)':>18} {'record/sim (CPU)':>17}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        record(args.tasks[0], args.seed, Path(tmp) / "warm-up")  # numba's cache, imports
        for task in args.tasks:
            sim_wall = rec_wall = sim_cpu = rec_cpu = float("inf")
            for i in range(args.repeat):
                sim, wall, cpu = simulate(task, args.seed)
                sim_wall, sim_cpu = min(sim_wall, wall), min(sim_cpu, cpu)
                rec, wall, cpu, mb = record(task, args.seed, Path(tmp) / str(i))
                rec_wall, rec_cpu = min(rec_wall, wall), min(rec_cpu, cpu)
            print(
                f"{task:<20} {sim / sim_wall:9.2f} {rec / rec_wall:12.2f} "
                f"{mb / rec_wall:7.2f} {rec_wall / sim_wall:11.2f}"
                f" {rec / rec_cpu:18.2f} {rec_cpu / sim_cpu:17.2f}"
            )


if __name__ == "__main__":
    main()
