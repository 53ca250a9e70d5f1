"""Teleoperation speed: sim seconds per wall second, one episode per task, both cameras at
224x224 rendered at 30 Hz, against a bare loop measured in the same run (``mj_step`` of the
follower and leader models plus the same rendering, nothing else).

Run: ``uv run python benchmarks/teleop_speed.py [--tasks ...] [--seed S] [--repeat N]``. With
``--repeat`` each time is the best of N alternating runs. Beside the wall-clock ratio it prints
the ratio of process CPU times, which a busy machine disturbs far less (everything here runs on
the calling thread, rendering included).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")  # as teleop sets it: render on this thread

import mujoco  # noqa: E402

from teleop.cameras import CameraRig
from teleop.config import HOME_Q, TeleopConfig
from teleop.session import Episode
from teleop.tasks.registry import TASKS


def full_loop(task: str, seed: int, config: TeleopConfig) -> tuple[float, float, float, int]:
    """(sim seconds, wall seconds, CPU seconds, physics steps) of one teleoperated episode
    with cameras."""
    with Episode(task, seed, config) as episode:
        start, cpu = time.perf_counter(), time.process_time()
        result = episode.run()
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        follower_model = episode.model
    return result.duration, wall, cpu, int(round(result.duration / follower_model.opt.timestep))


def bare_loop(task: str, seed: int, config: TeleopConfig, steps: int) -> tuple[float, float]:
    """(wall, CPU) seconds of ``steps`` mj_steps of both models plus the same rendering."""
    episode = Episode(task, seed, config, render=False)
    follower = mujoco.MjData(episode.model)
    follower.qpos[:7] = HOME_Q  # render the arm where the episode starts, not stretched up
    leader_model = episode.source.leader.model
    leader = mujoco.MjData(leader_model)
    leader.qpos[:7] = HOME_Q
    cameras = CameraRig(episode.model, config.camera)
    per_frame = 1.0 / (config.sample_rate * config.timestep)
    next_frame = 0.0
    start, cpu = time.perf_counter(), time.process_time()
    for step in range(steps):
        mujoco.mj_step(episode.model, follower)
        mujoco.mj_step(leader_model, leader)
        if step >= next_frame:
            cameras.render(follower)
            next_frame += per_frame
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    cameras.close()
    episode.close()
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="*", default=TASKS.names())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=1, help="best of N alternating runs")
    args = parser.parse_args()
    config = TeleopConfig()
    full_loop(args.tasks[0], args.seed, replace(config, max_duration=0.2))  # compile, load
    print(
        f"{'task':<20} {'sim s':>6} {'full x RT':>10} {'bare x RT':>10} {'full/bare':>10}"
        f" {'CPU full/bare':>14}"
    )
    for task in args.tasks:
        wall = cpu = bare_wall = bare_cpu = float("inf")
        for _ in range(args.repeat):
            sim, w, c, steps = full_loop(task, args.seed, config)
            wall, cpu = min(wall, w), min(cpu, c)
            w, c = bare_loop(task, args.seed, config, steps)
            bare_wall, bare_cpu = min(bare_wall, w), min(bare_cpu, c)
        print(
            f"{task:<20} {sim:6.1f} {sim / wall:10.2f} {sim / bare_wall:10.2f}"
            f" {wall / bare_wall:10.2f} {cpu / bare_cpu:14.2f}"
        )


if __name__ == "__main__":
    main()
