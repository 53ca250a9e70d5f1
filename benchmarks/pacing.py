"""Pacing of a person's episode to the wall clock: the relative error over 10 s of simulated
time, paced, against the same episode unpaced (the baseline, measured in the same run: how
many times faster than real time the loop runs, which is the headroom pacing waits away).

Run: ``uv run python benchmarks/pacing.py [--render]``. The input is a still hand (a replayed
event file), so the loop's cost is that of a person's episode without contact.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from teleop.config import TeleopConfig
from teleop.devices.base import DeviceInput, EpisodeEvent
from teleop.devices.pacer import WallClockPacer
from teleop.devices.person_session import run_person
from teleop.devices.replay import RecordedInput, ReplayDevice, TimedInput

SECONDS = 10.0


def _device() -> ReplayDevice:
    still = TimedInput(0.0, DeviceInput(np.zeros(6)))
    stop = TimedInput(SECONDS, DeviceInput(np.zeros(6), 0.0, (EpisodeEvent.STOP,)))
    return ReplayDevice(RecordedInput((still, stop)))


def _run(render: bool, pacer: WallClockPacer | None) -> tuple[float, float]:
    """(simulated s, wall s) of one episode."""
    config = TeleopConfig(max_duration=SECONDS + 1.0)
    start = time.perf_counter()
    report = run_person("pump_bottle", 0, _device(), config, [], render=render, pacer=pacer)
    return report.episodes[0].result.duration, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--render", action="store_true", help="render both cameras too")
    args = parser.parse_args()
    _run(args.render, None)  # warm-up: numba kernels and the renderer load once
    sim, wall = _run(args.render, None)
    pacer = WallClockPacer()
    paced_sim, paced_wall = _run(args.render, pacer)
    print(f"unpaced (baseline): {sim:.2f} s simulated in {wall:.2f} s: {sim / wall:.1f}x real time")
    print(
        f"paced: {paced_sim:.2f} s simulated in {paced_wall:.2f} s of wall clock (episode set-up "
        f"included); pacing error over the samples {100 * pacer.error:+.3f}%, "
        f"{pacer.overruns} overruns ({pacer.lost:.3f} s lost); paced/unpaced wall ratio "
        f"{paced_wall / wall:.2f}"
    )


if __name__ == "__main__":
    main()
