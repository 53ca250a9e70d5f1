"""Teleoperation speed: sim seconds per wall second, one episode per task, both cameras at
224x224 rendered at 30 Hz, against a bare loop measured in the same run: ``mj_step`` of the
follower and leader models plus the same rendering, nothing else.

The bare loop replays the episode: it starts both models from the episode's first state and
feeds each step the actuator and applied forces the full loop produced (captured in an
untimed run of the same seed), so it steps through the same contacts; before each frame it
restores the geom colours the task had then (the whiteboard hides cleaned ink), so it renders
the same frames. The time to load those inputs is measured alone and taken off. The script checks
that the replay ends in the episode's final state. For comparison it also prints the older
baseline: both models stepped at rest from the home pose (the arm sags under gravity, away
from the task), which renders cheaper frames.

Run: ``uv run python benchmarks/teleop_speed.py [--tasks ...] [--seed S] [--repeat N]``. With
``--repeat`` each time is the best of N alternating runs. Beside the wall-clock ratio it prints
the ratio of process CPU times, which a busy machine disturbs far less (everything here runs on
the calling thread, rendering included).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import dataclass, replace

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")  # as teleop sets it: render on this thread

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from teleop.cameras import CameraRig
from teleop.config import HOME_Q, TeleopConfig
from teleop.robot.follower import Follower
from teleop.session import Episode
from teleop.tasks.registry import TASKS

_INPUTS = (
    mujoco.mjtState.mjSTATE_CTRL
    | mujoco.mjtState.mjSTATE_QFRC_APPLIED
    | mujoco.mjtState.mjSTATE_XFRC_APPLIED
)
_START = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class Replay:
    """One model's run: its first state and every step's inputs (steps, size)."""

    model: mujoco.MjModel
    start: np.ndarray
    inputs: np.ndarray
    final_qpos: np.ndarray


def _state(model: mujoco.MjModel, data: mujoco.MjData, spec: int) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, out, spec)
    return out


def full_loop(task: str, seed: int, config: TeleopConfig) -> tuple[float, float, float, int]:
    """(sim seconds, wall seconds, CPU seconds, physics steps) of one teleoperated episode
    with cameras."""
    with Episode(task, seed, config) as episode:
        start, cpu = time.perf_counter(), time.process_time()
        result = episode.run()
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        follower_model = episode.model
    return result.duration, wall, cpu, int(round(result.duration / follower_model.opt.timestep))


@dataclass(frozen=True)
class Frames:
    """When the episode rendered: after which step (0: before the first) and the follower
    model's geom colours then (frames, ngeom, 4)."""

    steps: list[int]
    rgba: np.ndarray


def capture(task: str, seed: int, config: TeleopConfig) -> tuple[list[Replay], Frames]:
    """Untimed run of the same episode: both models' inputs per step and its frames."""
    with Episode(task, seed, config, render=False) as episode:
        leader = episode.source.leader
        models = [(episode.model, episode.follower.data), (leader.model, leader.data)]
        logs: list[list[np.ndarray]] = [[], []]

        def record(_: Follower) -> None:
            for log, (model, data) in zip(logs, models, strict=True):
                log.append(_state(model, data, _INPUTS))

        samples = episode.samples(on_step=record)
        next(samples)  # the first sample: both models reset, nothing stepped yet
        starts = [_state(model, data, _START) for model, data in models]
        steps, rgba = [0], [episode.model.geom_rgba.copy()]
        for _ in samples:
            steps.append(len(logs[0]))
            rgba.append(episode.model.geom_rgba.copy())
        return [
            Replay(model, start, np.array(log), data.qpos.copy())
            for (model, data), start, log in zip(models, starts, logs, strict=True)
        ], Frames(steps, np.array(rgba))


def bare_replay(
    config: TeleopConfig, replays: list[Replay], frames: Frames
) -> tuple[float, float, float]:
    """(wall, CPU) seconds of the replayed mj_steps and rendering, input loading taken off,
    and the largest |qpos| difference from the episode's final state."""
    datas = [mujoco.MjData(r.model) for r in replays]
    (fm, fd), (lm, ld) = [(r.model, d) for r, d in zip(replays, datas, strict=True)]
    for r, d in zip(replays, datas, strict=True):
        mujoco.mj_setState(r.model, d, r.start, _START)
    fin, lin = replays[0].inputs, replays[1].inputs
    frame = np.full(len(fin) + 1, -1)
    frame[frames.steps] = np.arange(len(frames.steps))
    cameras = CameraRig(fm, config.camera)
    set_state, step, rgba = mujoco.mj_setState, mujoco.mj_step, fm.geom_rgba
    start, cpu = time.perf_counter(), time.process_time()
    rgba[:] = frames.rgba[0]
    cameras.render(fd)
    for k in range(len(fin)):
        set_state(fm, fd, fin[k], _INPUTS)
        set_state(lm, ld, lin[k], _INPUTS)
        step(fm, fd)
        step(lm, ld)
        if frame[k + 1] >= 0:
            rgba[:] = frames.rgba[frame[k + 1]]
            cameras.render(fd)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    cameras.close()
    drift = max(
        float(np.abs(d.qpos - r.final_qpos).max()) for r, d in zip(replays, datas, strict=True)
    )
    # The same loop with only the input loading, to take it off.
    start_l, cpu_l = time.perf_counter(), time.process_time()
    for k in range(len(fin)):
        set_state(fm, fd, fin[k], _INPUTS)
        set_state(lm, ld, lin[k], _INPUTS)
        _ = frame[k + 1] >= 0
    load_wall, load_cpu = time.perf_counter() - start_l, time.process_time() - cpu_l
    return wall - load_wall, cpu - load_cpu, drift


def bare_at_rest(task: str, seed: int, config: TeleopConfig, steps: int) -> float:
    """Wall seconds of the older baseline: ``steps`` mj_steps of both models from the home
    pose with no input, rendering at the sample rate."""
    episode = Episode(task, seed, config, render=False)
    follower = mujoco.MjData(episode.model)
    follower.qpos[:7] = HOME_Q
    leader_model = episode.source.leader.model
    leader = mujoco.MjData(leader_model)
    leader.qpos[:7] = HOME_Q
    cameras = CameraRig(episode.model, config.camera)
    per_frame = 1.0 / (config.sample_rate * config.timestep)
    next_frame = 0.0
    start = time.perf_counter()
    for step in range(steps):
        mujoco.mj_step(episode.model, follower)
        mujoco.mj_step(leader_model, leader)
        if step >= next_frame:
            cameras.render(follower)
            next_frame += per_frame
    wall = time.perf_counter() - start
    cameras.close()
    episode.close()
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", choices=TASKS.names(), default=TASKS.names())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=1, help="best of N alternating runs")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat must be at least 1, got {args.repeat}")
    if args.seed < 0:
        parser.error(f"--seed must be 0 or more, got {args.seed}")
    config = TeleopConfig()
    full_loop(args.tasks[0], args.seed, replace(config, max_duration=0.2))  # compile, load
    print(
        f"{'task':<20} {'sim s':>6} {'full x RT':>10} {'bare x RT':>10} {'full/bare':>10}"
        f" {'CPU full/bare':>14} {'replay drift':>13} {'full/at rest':>13}"
    )
    for task in args.tasks:
        replays, frames = capture(task, args.seed, config)
        wall = cpu = bare_wall = bare_cpu = rest_wall = float("inf")
        for _ in range(args.repeat):
            sim, w, c, steps = full_loop(task, args.seed, config)
            wall, cpu = min(wall, w), min(cpu, c)
            w, c, drift = bare_replay(config, replays, frames)
            bare_wall, bare_cpu = min(bare_wall, w), min(bare_cpu, c)
            rest_wall = min(rest_wall, bare_at_rest(task, args.seed, config, steps))
        print(
            f"{task:<20} {sim:6.1f} {sim / wall:10.2f} {sim / bare_wall:10.2f}"
            f" {wall / bare_wall:10.2f} {cpu / bare_cpu:14.2f} {drift:13.1e}"
            f" {wall / rest_wall:13.2f}"
        )


if __name__ == "__main__":
    main()
