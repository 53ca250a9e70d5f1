"""Pacing of the 1 kHz control loop under the slow-fast policy: does a slow backbone's chunk
block it? The same episode runs three times in one process, the loop paced at real time (each
physics step waits for its 1 ms slot, as a robot's loop does): the policy driven by a fast
backbone (the baseline: a chunk of held joints, microseconds), by a deliberately slow one (the
same chunk after a ``--chunk-ms`` sleep, 300 ms by default, standing in for a large VLA on this
CPU) asked for inline at the chunk's end, and by the slow one prefetched ``--prefetch`` ticks
before the chunk's end in a thread (``adapter.policy``, ``vtb eval --prefetch``). Each physics
step's wall period is measured (from one step's end to the next's), and printed as percentiles
with the steps over the 1 ms deadline, the deadlines lost (a step of 300 ms spans 300 of them)
and the ratios to the baseline; the first 40 ms, where the first chunk is asked for before
the robot moves, are left out.

Inline, the policy calls the backbone at a chunk's first tick: a chunk's inference is one long
step of the loop. In simulation that costs wall time only (simulated time waits), which is why
evaluation is not affected either way; on a real 1 kHz loop it is a missed deadline of that
length. Prefetched, the loop goes on while the backbone thinks, as long as it needs less than
the prefetch's ticks. No adapter here: its per-tick cost is ``benchmarks/adapter_speed.py``'s.

Run: ``uv run python benchmarks/loop_pacing.py [--chunk-ms 300] [--prefetch 15] [--seconds 10]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from adapter.policy import SlowFastPolicy
from dataset.backbone import Observation
from dataset.backbones.hold import HoldBackbone
from teleop.config import TeleopConfig
from teleop.session import Episode

TASK = "pump_bottle"
START_STEPS = 40
"""Steps left out at the start: the first chunk is asked for before the robot moves (inline
in every run, as there is no chunk to prefetch it from)."""


class SlowBackbone(HoldBackbone):
    """The hold backbone's chunk, ``seconds`` late: a backbone slower than its chunk's budget."""

    def __init__(self, seconds: float, horizon: int = 50) -> None:
        super().__init__(horizon)
        self.seconds = seconds

    @property
    def id(self) -> str:
        return f"slow-hold:{self.horizon}:{self.seconds}"

    def predict_chunk(self, observation: Observation) -> np.ndarray:
        time.sleep(self.seconds)
        return super().predict_chunk(observation)


def _periods(
    backbone: HoldBackbone, seconds: float, prefetch: int = 0, paced: bool = True
) -> tuple[np.ndarray, int, float]:
    """(wall s of every physics step, chunks predicted, the physics step s) of one episode;
    ``paced``: each step waits for its slot of real time."""
    config = TeleopConfig(max_duration=seconds)
    holder: dict = {}

    def factory(task, visible, seed):
        holder["policy"] = SlowFastPolicy(
            backbone,
            None,
            tool=task.tool,
            visible=visible,
            instruction=task.instruction,
            seed=seed,
            prefetch_ticks=prefetch,
        )
        return holder["policy"]

    stamps: list[float] = []

    def on_step(follower) -> None:
        if paced:  # the next step's slot: where the loop would be on a real-time clock
            wait = stamps[0] + len(stamps) * config.timestep - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        stamps.append(time.perf_counter())

    with Episode(TASK, 0, config, render=False, source_factory=factory) as episode:
        for _ in episode.samples(on_step=on_step):
            if not stamps:  # the first sample comes before the first step (and its chunk)
                stamps.append(time.perf_counter())
    periods = np.diff(np.asarray(stamps))[START_STEPS:]
    return periods, holder["policy"].backbone_calls, config.timestep


def _summary(name: str, periods: np.ndarray, chunks: int, dt: float) -> dict[str, float]:
    p50, p99, p999 = np.percentile(periods, [50, 99, 99.9])
    over = periods > dt
    lost = float(np.sum(np.ceil(periods[over] / dt) - 1))
    row = {"p50": p50, "p99": p99, "p999": p999, "max": periods.max(), "over": over.sum()}
    row["lost"] = lost
    print(
        f"{name}: {len(periods)} steps, {chunks} chunks; step period p50 {1e3 * p50:.3f} ms, "
        f"p99 {1e3 * p99:.3f} ms, p99.9 {1e3 * p999:.3f} ms, max {1e3 * periods.max():.1f} ms; "
        f"{int(over.sum())} steps over the {1e3 * dt:.0f} ms deadline, {lost:.0f} deadlines lost"
    )
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--chunk-ms", type=float, default=300.0, help="the slow backbone's delay")
    parser.add_argument(
        "--prefetch", type=int, default=15, help="ticks of prefetch for the third run (30 Hz)"
    )
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated s per episode")
    args = parser.parse_args()
    _periods(HoldBackbone(), 1.0, paced=False)  # warm-up: numba kernels and the scene compile
    fast = _summary("fast backbone (baseline)", *_periods(HoldBackbone(), args.seconds))
    slow_backbone = SlowBackbone(args.chunk_ms / 1e3)
    slow = _summary(
        f"slow backbone ({args.chunk_ms:.0f} ms a chunk), inline",
        *_periods(slow_backbone, args.seconds),
    )
    ahead = _summary(
        f"slow backbone, prefetched {args.prefetch} ticks ({1e3 * args.prefetch / 30:.0f} ms) "
        "ahead",
        *_periods(slow_backbone, args.seconds, prefetch=args.prefetch),
    )
    for name, row in (("inline", slow), ("prefetched", ahead)):
        print(
            f"{name}/fast: max step period {row['max'] / fast['max']:.1f}x, p99.9 "
            f"{row['p999'] / fast['p999']:.1f}x; deadlines lost {row['lost']:.0f} against "
            f"{fast['lost']:.0f}"
        )
    for name, row in (("inline", slow), ("prefetched", ahead)):
        blocked = row["max"] >= 0.9 * args.chunk_ms / 1e3
        print(
            f"{name}: the chunk's inference blocks the loop (its longest step lasts the chunk)"
            if blocked
            else f"{name}: the loop is not blocked by the chunk's inference"
        )


if __name__ == "__main__":
    main()
