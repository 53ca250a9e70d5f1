"""How far shadow labels lie from the policy's command: tool-point distance per phase.

Run: ``uv run python scripts/shadow_label_gap.py ROLLOUTS... --task pump_bottle``. ROLLOUTS are
``vtb record-policy --labeller operator`` recordings (files or folders). Prints, per operator
phase and contact flag, the frames and the median, 90th percentile and largest distance
between the tool point of the label (``/operator/label``) and of the policy's command, mm
(``study.recipes.label_gap``): a label that winds up runs tens of centimetres from the robot.
With ``--per-rollout`` it adds, per rollout and group, the median offset along each world axis,
which says what the label asks for where it lies far from the command.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from core.errors import VtbError
from recorder.reader import episode_files
from study.recipes.label_gap import (
    gap_rows,
    offset_rows,
    pooled_gaps,
    read_offsets,
    render_label_gaps,
    render_label_offsets,
)
from teleop.tasks.registry import TASKS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("rollouts", nargs="+", type=Path, help="recordings or folders")
    parser.add_argument("--task", required=True, help=f"one of: {', '.join(TASKS.names())}")
    parser.add_argument(
        "--per-rollout",
        action="store_true",
        help="also each rollout's median label-minus-command offset per axis, mm",
    )
    args = parser.parse_args(argv)
    try:
        files = sorted(episode_files(args.rollouts, include_partial=False, require=True))
        offsets = read_offsets(files, args.task)
    except VtbError as exc:
        print(f"shadow_label_gap: {exc}", file=sys.stderr)
        return 2
    print(f"{len(files)} rollouts\n\n{render_label_gaps(gap_rows(pooled_gaps(offsets)))}")
    if args.per_rollout:
        print(f"\n{render_label_offsets(offset_rows(offsets))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
