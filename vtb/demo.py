"""``vtb demo``: one scripted teleoperation episode of the default task, with camera frames."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from teleop.cli import describe
from teleop.errors import OutputExistsError
from teleop.session import Episode
from teleop.tasks.registry import DEFAULT_TASK, TASKS


def _cmd_demo(args: argparse.Namespace) -> int:
    TASKS.create(args.task)
    out = Path(args.out)
    if out.exists():
        raise OutputExistsError(out)
    start = time.perf_counter()
    frames: dict[str, np.ndarray] = {}
    peak_offset = 0.0
    with Episode(args.task, args.seed) as episode:
        print(f"task {args.task}: {episode.task.instruction!r}, seed {args.seed}")
        for sample in episode.samples():
            offset = sample.pose_desired.position[2] - sample.pose_executed.position[2]
            if abs(offset) > abs(peak_offset):
                peak_offset = offset
                frames = dict(sample.images or {})
            if round(sample.time * 30) % 30 == 0:
                print(
                    f"  t={sample.time:5.1f} s {sample.phase:<9} "
                    f"fz_est={sample.wrench_ext[2]:7.2f} N "
                    f"fz_true={sample.contact_wrench[2]:7.2f} N "
                    f"z_des-z_exe={100 * offset:5.2f} cm cue={sample.progress.phase_cue:.2f}",
                    flush=True,
                )
        result = episode.result
    wall = time.perf_counter() - start
    print(describe(result))
    print(f"peak desired-minus-executed z offset {100 * peak_offset:.2f} cm")
    print(
        f"{result.duration:.1f} s simulated in {wall:.1f} s "
        f"({result.duration / wall:.1f}x real time)"
    )
    import cv2

    tmp = out.with_name(out.name + ".partial")
    tmp.mkdir(parents=True, exist_ok=False)
    for name, image in frames.items():
        cv2.imwrite(str(tmp / f"{name}_at_peak_force.png"), image[:, :, ::-1])
    tmp.rename(out)
    print(f"camera frames at the peak offset written to {out}/")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run one scripted teleoperation episode and save frames")
    p.add_argument("--task", default=DEFAULT_TASK, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--out", default="out/demo", help="folder for the frames; must not exist")
    p.set_defaults(func=_cmd_demo)
