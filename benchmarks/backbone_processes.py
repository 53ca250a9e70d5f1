"""A backbone policy's training steps per second on one process against two, on a real export.

Each policy (ACT, diffusion, SmolVLA at the study's sizes) trains ``--steps`` steps through
``vtb train-backbone``'s own function, once on one process (the baseline, with the threads
a training alone takes: every core) and once on two one-thread processes, each taking half of
every batch (``core.run.data_parallel``), in turn for ``--rounds`` rounds. The rate is taken
between the first and the last checkpoint line (every ``--every`` steps), so neither the
helpers' start nor the imports count; each row is the median of its rounds and the ratio is
against the one-process rate of the same policy measured in the same run.

Run: ``uv run python benchmarks/backbone_processes.py EXPORT [--policies act diffusion smolvla]``
with ``EXPORT`` a ``vtb export`` of recorded demonstrations (a recipe cell's ``lerobot``).
"""

from __future__ import annotations

import argparse
import re
import statistics
import tempfile
import time
from pathlib import Path

from study.training.backbone_train_config import BackboneTrainConfig
from study.training.train_backbone import train_backbone

LINE = re.compile(r": step (\d+) of \d+")


def steps_per_second(export: Path, policy: str, processes: int, steps: int, every: int) -> float:
    marks: list[tuple[int, float]] = []

    def log(line: str) -> None:
        found = LINE.search(line)
        if found:
            marks.append((int(found.group(1)), time.perf_counter()))

    cfg = BackboneTrainConfig(
        steps=steps + every, policy=policy, processes=processes, checkpoint_every=every
    )
    with tempfile.TemporaryDirectory(prefix="vtb-bench-") as tmp:
        train_backbone(export, Path(tmp) / "run", cfg, progress=False, log=log)
    (first, t0), (last, t1) = marks[0], marks[-1]
    return (last - first) / (t1 - t0)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("export", type=Path, help="a vtb export (LeRobot dataset)")
    parser.add_argument("--policies", nargs="+", default=["act", "diffusion", "smolvla"])
    parser.add_argument("--steps", type=int, default=60, help="timed steps a run")
    parser.add_argument("--every", type=int, default=10, help="steps between checkpoint lines")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args(argv)
    print("| policy | processes | steps/s | against one process |")
    print("| --- | --- | --- | --- |")
    for policy in args.policies:
        rates: dict[int, list[float]] = {1: [], 2: []}
        for _ in range(args.rounds):
            for processes in (1, 2):
                rate = steps_per_second(args.export, policy, processes, args.steps, args.every)
                rates[processes].append(rate)
        base = statistics.median(rates[1])
        for processes in (1, 2):
            rate = statistics.median(rates[processes])
            print(f"| {policy} | {processes} | {rate:.2f} | {rate / base:.2f} |", flush=True)


if __name__ == "__main__":
    main()
