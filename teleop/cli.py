"""Command-line subcommands of the teleop package: ``vtb tasks`` (:mod:`teleop.taskdev.cli`) and
``vtb teleop``."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING

from core.errors import ConfigError, require_seed
from teleop.config import CameraConfig, TeleopConfig
from teleop.taskdev import cli as tasks_cli
from teleop.tasks.registry import DEFAULT_TASK, TASKS

if TYPE_CHECKING:
    from teleop.sample import EpisodeResult

# The simulation (MuJoCo, pinocchio, the numba kernels) loads inside the commands, after their
# input is checked: building the parser, and so ``vtb --help``, imports none of it.


def parse_size(text: str) -> tuple[int, int]:
    """``--camera-size WxH`` in pixels."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"--camera-size must look like 224x224, got {text!r}") from None
    return w, h


def describe(result: EpisodeResult) -> str:
    """One line per episode: outcome, duration and peak force."""
    reflex = (
        f" reflex at {result.reflex.time:.2f} s ({result.reflex.reason})" if result.reflex else ""
    )
    return (
        f"{result.task} seed {result.seed}: strict={'yes' if result.success_strict else 'no'} "
        f"loose={'yes' if result.success_loose else 'no'} duration={result.duration:.2f} s "
        f"peak_force={result.peak_force:.1f} N{reflex}"
    )


def _cmd_teleop(args: argparse.Namespace) -> int:
    TASKS.create(args.task)  # unknown names fail before any work
    if args.episodes < 1:
        raise ConfigError(f"--episodes must be at least 1, got {args.episodes}")
    require_seed("--seed", args.seed)
    width, height = parse_size(args.camera_size)
    config = TeleopConfig(camera=CameraConfig(width=width, height=height))
    from teleop.session import Episode

    strict = loose = 0
    start = time.perf_counter()
    sim = 0.0
    for i in range(args.episodes):
        with Episode(args.task, args.seed + i, config, render=args.render) as episode:
            result = episode.run()
        sim += result.duration
        strict += result.success_strict
        loose += result.success_loose
        print(describe(result), flush=True)
    wall = time.perf_counter() - start
    n = args.episodes
    print(
        f"{args.task}: strict {strict}/{n} ({100 * strict / n:.0f}%), loose {loose}/{n} "
        f"({100 * loose / n:.0f}%), {sim:.1f} s simulated in {wall:.1f} s"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add this package's subcommands to the ``vtb`` parser."""
    tasks_cli.register(sub)
    p = sub.add_parser(
        "teleop",
        help="run scripted bilateral teleoperation episodes headless and report success",
        description="Episode i uses seed S + i. Nothing is written; use 'vtb record' to record.",
    )
    p.add_argument("--task", default=DEFAULT_TASK, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument("--episodes", type=int, default=1, help="number of episodes (default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--camera-size", default="224x224", help="WxH of both cameras")
    p.add_argument("--render", action="store_true", help="also render the cameras (slower)")
    p.set_defaults(func=_cmd_teleop)
