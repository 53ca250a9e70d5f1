"""How far shadow labels lie from the policy's command: tool-point distance per phase.

Run: ``uv run python scripts/shadow_label_gap.py ROLLOUTS... --task pump_bottle``. ROLLOUTS are
``vtb record-policy --labeller operator`` recordings (files or folders). Prints, per operator
phase and contact flag, the frames and the median, 90th percentile and largest distance
between the tool point of the label (``/operator/label``) and of the policy's command, mm:
a label that winds up runs tens of centimetres from the robot.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from core.errors import VtbError
from recorder.reader import episode_files, read_episode
from teleop.robot.panda_model import PandaDynamics
from teleop.tasks.registry import TASKS


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("rollouts", nargs="+", type=Path, help="recordings or folders")
    parser.add_argument("--task", required=True, help=f"one of: {', '.join(TASKS.names())}")
    args = parser.parse_args()
    try:
        dynamics = PandaDynamics(type(TASKS.create(args.task)).tool)
        files = sorted(episode_files(args.rollouts, include_partial=False, require=True))
        gaps: dict[tuple[str, bool], list[float]] = defaultdict(list)
        for path in files:
            ep = read_episode(path, images=False)
            if ep.label is None:
                raise VtbError(f"{path}: no /operator/label (not a shadow rollout)")
            fingers = ep.q[0, 7:]
            for phase, touching, label, command in zip(
                ep.phase, ep.contact, ep.label[:, :7], ep.q_des, strict=True
            ):
                a = dynamics.tool_pose(np.r_[label, fingers])[0]
                b = dynamics.tool_pose(np.r_[command, fingers])[0]
                gaps[(phase, bool(touching))].append(1000 * float(np.linalg.norm(a - b)))
    except VtbError as exc:
        print(f"shadow_label_gap: {exc}", file=sys.stderr)
        return 2
    print(f"{len(files)} rollouts\n")
    print("| phase | in contact | frames | median (mm) | p90 (mm) | max (mm) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for (phase, touching), values in sorted(gaps.items()):
        v = np.asarray(values)
        row = f"{np.median(v):.1f} | {np.percentile(v, 90):.1f} | {v.max():.1f}"
        print(f"| {phase} | {'yes' if touching else 'no'} | {len(v)} | {row} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
