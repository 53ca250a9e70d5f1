"""Command-line subcommands of the recorder: ``vtb record``, ``vtb verify``, ``vtb recover``."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from core.errors import (
    InputFileError,
    require_output,
    require_output_folder,
    require_positive,
    require_seed,
)
from core.executors.factory import add_executor_arguments, executor_of
from teleop.cli import describe, parse_size
from teleop.config import CameraConfig, TeleopConfig
from teleop.disturbance.spec import allowed, parse_disturb
from teleop.tasks.registry import DEFAULT_TASK, TASKS

if TYPE_CHECKING:
    from recorder.record import RecordedSummary

# The simulation and the MCAP code load inside the commands, after their input is checked:
# building the parser, and so ``vtb --help``, imports none of it.


def _cmd_record(args: argparse.Namespace) -> int:
    width, height = parse_size(args.camera_size)
    config = TeleopConfig(camera=CameraConfig(width=width, height=height))
    require_seed("--seed", args.seed)
    TASKS.require(args.task)
    require_positive("--episodes", args.episodes)
    require_positive("--workers", args.workers)
    disturb = parse_disturb(args.disturb) if args.disturb is not None else ()
    out = Path(args.out)
    require_output_folder("--out", out)
    executor = executor_of(args)  # Ray starts at its first use
    from tqdm import tqdm

    from recorder.record import record_many

    episodes_bar = tqdm(
        total=args.episodes,
        desc="episodes",
        unit="ep",
        position=0,
        file=sys.stderr,
        disable=args.quiet,
    )
    sim_bar = tqdm(
        desc="sim time",
        unit="s",
        position=1,
        file=sys.stderr,
        bar_format="{desc}: {n:.1f} s [{elapsed}, {rate_fmt}]",
        disable=args.quiet,
    )
    start = time.perf_counter()

    def on_episode(summary: RecordedSummary) -> None:
        episodes_bar.update(1)
        tqdm.write(
            f"{describe(summary.result)} -> {summary.path} ({summary.megabytes:.2f} MB on disk)"
        )

    try:
        with executor:
            summaries = record_many(
                TASKS.create(args.task).name,
                args.episodes,
                out,
                args.seed,
                args.workers,
                config,
                on_episode,
                lambda dt: sim_bar.update(dt),
                executor=executor,
                disturb=disturb,
            )
    finally:
        episodes_bar.close()
        sim_bar.close()
    wall = time.perf_counter() - start
    n = len(summaries)
    strict = sum(s.result.success_strict for s in summaries)
    loose = sum(s.result.success_loose for s in summaries)
    sim = sum(s.result.duration for s in summaries)
    size = sum(s.megabytes for s in summaries)
    print(
        f"{args.task}: {n} episodes in {out}: strict {strict}/{n}, loose {loose}/{n}, "
        f"{sim:.1f} s simulated in {wall:.1f} s ({sim / wall:.1f}x real time), "
        f"{size:.2f} MB on disk"
    )
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from recorder.reader import episode_files
    from recorder.verify import verify_file

    files = episode_files(args.paths, require=True)
    failed = 0
    for path in files:
        row = verify_file(path, allow_incomplete=args.allow_incomplete)
        failed += not row.ok
        print(row.line())
    print(f"{len(files) - failed} of {len(files)} files pass")
    return 1 if failed else 0


def _cmd_recover(args: argparse.Namespace) -> int:
    source = Path(args.input)
    if not source.is_file():
        raise InputFileError(
            source, "is a folder, not a file" if source.is_dir() else "no such file"
        )
    require_output("--output", args.output)
    from recorder.recover import recover

    kept, damage = recover(args.input, args.output)
    print(
        f"{args.output}: {kept} messages recovered from {args.input}"
        + (f" (damage: {damage})" if damage else " (the source was intact)")
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "record",
        help="record scripted teleoperation episodes to MCAP, headless",
        description="Episode i uses seed S + i, whatever the worker count. Each file is written "
        "as NAME.mcap.partial and renamed to NAME.mcap when the episode ends.",
    )
    p.add_argument("--task", default=DEFAULT_TASK, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument("--episodes", type=int, default=1, help="number of episodes (default 1)")
    p.add_argument("--out", required=True, help="output folder (created if missing)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--workers", type=int, default=1, help="parallel processes (default 1)")
    p.add_argument("--camera-size", default="224x224", help="WxH of both cameras")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--disturb",
        metavar="SPEC[,SPEC...]",
        help="disturbed demonstrations (DART): seeded, bounded offsets between the leader and "
        "the follower, recorded on /disturbance; the label stays the operator's command. "
        f"Families: {allowed()}. Default: off",
    )
    add_executor_arguments(p)
    p.set_defaults(func=_cmd_record)
    p = sub.add_parser("verify", help="check recordings; exits non-zero if any file fails")
    p.add_argument("paths", nargs="+", help="MCAP files or folders")
    p.add_argument(
        "--allow-incomplete",
        action="store_true",
        help="do not fail files that are readable but incomplete",
    )
    p.set_defaults(func=_cmd_verify)
    p = sub.add_parser("recover", help="rewrite a damaged recording into a valid MCAP file")
    p.add_argument("input", help="damaged MCAP file (for example NAME.mcap.partial)")
    p.add_argument("-o", "--output", required=True, help="new file; must not exist")
    p.set_defaults(func=_cmd_recover)
