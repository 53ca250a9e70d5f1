"""Training beside a recording: ``vtb train-backbone``'s steps per second alone, and beside one
``vtb record`` process running at the same time, with the thread count every torch command
picks (``dataset.torch_threads``: the cores of its affinity over its worker count). The aim
(issue 14): beside the recording, training slows by at most 2x.

Run: ``uv run python benchmarks/train_beside_record.py [--steps N] [--threads T]``. It records
two short pump_bottle episodes and exports them into a temporary folder first; steps per
second are (N - 10) / (time of N steps - time of 10 steps), so the setup does not count. The
default takes about a minute. ``OMP_WAIT_POLICY=ACTIVE`` in the environment measures torch's
spinning threads instead (``teleop`` sets PASSIVE unless it is set).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import teleop  # noqa: F401  (first: headless GL; torch's OpenMP threads sleep at barriers)

# isort: split
import torch

from dataset.export import export
from dataset.torch_threads import use_torch_threads
from recorder.record import record_episode
from study.training.train_backbone import BackboneTrainConfig, train_backbone
from teleop.config import CameraConfig, TeleopConfig
from teleop.session import Episode

WARMUP = 10
"""Steps of the shorter run, whose time is subtracted (dataset, policy, first batches)."""


def steps_per_second(root: Path, work: Path, steps: int) -> float:
    times = []
    for n in (WARMUP, steps):
        out = work / f"ckpt_{n}_{time.monotonic_ns()}"
        start = time.perf_counter()
        train_backbone(root, out, BackboneTrainConfig(steps=n), progress=False, log=lambda s: None)
        times.append(time.perf_counter() - start)
    return (steps - WARMUP) / (times[1] - times[0])


def start_recording(folder: Path) -> subprocess.Popen:
    """``vtb record`` in its own process, returned once it is recording (its first file)."""
    cmd = [sys.executable, "-m", "vtb.cli", "record", "--task", "pump_bottle"]
    cmd += ["--episodes", "1000", "--out", str(folder), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not any(folder.glob("*.partial")):
        if proc.poll() is not None:
            raise RuntimeError(f"vtb record exited with {proc.returncode}")
        time.sleep(0.1)
    return proc


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=120, help="training steps per timing")
    parser.add_argument("--threads", type=int, help="torch threads (default: the rule)")
    args = parser.parse_args()
    if args.steps <= WARMUP:
        parser.error(f"--steps must exceed {WARMUP}")
    threads = use_torch_threads()
    if args.threads:
        torch.set_num_threads(threads := args.threads)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        config = TeleopConfig(max_duration=8.0, camera=CameraConfig(width=64, height=48))
        for seed in (1, 2):
            with Episode("pump_bottle", seed, config) as episode:
                record_episode(episode, work / f"pump_bottle_{seed:06d}.mcap")
        root = work / "lerobot"
        export([work], root, include_incomplete=True, log=lambda s: None, progress=False)
        print(f"cores {len(os.sched_getaffinity(0))}, torch threads {threads}", flush=True)
        alone = steps_per_second(root, work, args.steps)
        print(f"train-backbone alone: {alone:.1f} steps/s", flush=True)
        recording = start_recording(work / "recording")
        try:
            beside = steps_per_second(root, work, args.steps)
        finally:
            recording.terminate()
            recording.wait()
    print(f"beside one vtb record: {beside:.1f} steps/s")
    print(f"slowdown: {alone / beside:.2f}x (aim: at most 2x)")


if __name__ == "__main__":
    main()
