"""Estimated against true contact force, in contact, on unseen seeds of every task.

Run: ``uv run python scripts/estimator_check.py --episodes 5 --seed 100000``. Prints per task
the RMS force error against the truth filtered at the observer's bandwidth (and against the
raw truth) and the mean z bias; the aims are at most 3 N RMS and 10% bias.
"""

from __future__ import annotations

import argparse

import numpy as np

import teleop  # noqa: F401  (headless GL before mujoco loads)
from teleop.tasks.registry import TASKS
from teleop.validation import estimation_error


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=TASKS.names())
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=100000)
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {args.episodes}")
    for name in args.tasks:
        TASKS.create(name)
    print("| task | steps in contact | touching | RMS error (N) | RMS vs raw truth (N)", end="")
    print(" | mean z est / true (N) | z bias |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in args.tasks:
        errs = [estimation_error(name, args.seed + i) for i in range(args.episodes)]
        w = np.array([e.steps for e in errs], dtype=float)
        n = w.sum()

        def mean(values: list[float], w: np.ndarray = w, n: float = n) -> float:
            return float(np.sum(w * np.asarray(values)) / n)

        rms = np.sqrt(mean([e.rms_force**2 for e in errs]))
        raw = np.sqrt(mean([e.rms_force_raw**2 for e in errs]))
        est, true = mean([e.mean_z_estimated for e in errs]), mean([e.mean_z_true for e in errs])
        touching = mean([e.contact_fraction for e in errs])
        print(
            f"| {name} | {int(n)} | {100 * touching:.0f}% | {rms:.2f} | {raw:.2f} | "
            f"{est:.2f} / {true:.2f} | {100 * (est - true) / abs(true):+.1f}% |",
            flush=True,
        )


if __name__ == "__main__":
    main()
