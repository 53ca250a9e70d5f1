"""Command-line subcommands of the viewer: ``vtb view`` and ``vtb plot``."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from core.errors import ConfigError, require_output
from dataset.lerobot_root import require_dataset
from viewer.display import require_display

# Rerun, matplotlib, MCAP and the robot model load inside the commands: a refused path or flag
# returns at once, and building the parser (``vtb --help``) imports none of them.


def _warn(command: str, what: object, note: str) -> None:
    """One line on stderr; the command still succeeds."""
    if note:
        print(f"vtb {command}: warning: {what}: {note}", file=sys.stderr)


def _cmd_view_dataset(args: argparse.Namespace) -> int:
    if args.episodes:
        raise ConfigError(
            "--dataset ROOT shows an exported episode: give it or EPISODE.mcap files, not both"
        )
    if args.serve or args.spawn:
        raise ConfigError("--dataset ROOT only saves an .rrd (--save OUT.rrd), no --serve/--spawn")
    if args.episode < 0:
        raise ConfigError(f"--episode must be 0 or more, got {args.episode}")
    out = Path(args.save or f"{Path(args.dataset).name}_episode_{args.episode:06d}.rrd")
    require_output("--save", out)
    total = require_dataset(args.dataset).get("total_episodes")
    if isinstance(total, int) and args.episode >= total:
        raise ConfigError(f"--episode must be in 0..{total - 1}, got {args.episode}")
    from viewer.completeness import dataset_episode_incompleteness
    from viewer.dataset_view import save_dataset_view

    keys = save_dataset_view(args.dataset, args.episode, out, repo_id=args.repo_id)
    note = dataset_episode_incompleteness(Path(args.dataset), args.episode)
    _warn("view", f"{args.dataset} episode {args.episode}", note)
    print(
        f"wrote {out}: {len(keys)} scalar columns ({', '.join(keys)}) and the videos; "
        f"open it with: uv run rerun {out}"
    )
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    if args.dataset is not None:
        return _cmd_view_dataset(args)
    if not args.episodes:
        raise ConfigError("give one or more EPISODE.mcap files (or --dataset ROOT)")
    if args.save:
        require_output("--save", args.save)
    from recorder.reader import episode_files

    if args.spawn:
        require_display("--spawn", "--save OUT.rrd or --serve")
    files = episode_files(args.episodes, require=True)
    from viewer.completeness import incompleteness
    from viewer.view import ViewMode, default_mode, live_view, load_episodes, save_view

    mode = (
        ViewMode.SAVE
        if args.save
        else ViewMode.SERVE
        if args.serve
        else ViewMode.SPAWN
        if args.spawn
        else default_mode()
    )
    episodes = load_episodes(files)
    out = Path(args.save or f"{episodes[0].episode_id}.rrd")
    if mode is ViewMode.SAVE and not args.save:
        require_output("--save", out)  # the default name, next to the current folder
    for episode in episodes:
        _warn("view", episode.path, incompleteness(episode))
    if mode is ViewMode.SAVE:
        start = time.perf_counter()
        save_view(episodes, out)
        print(
            f"wrote {out} ({len(episodes)} episode(s)) in {time.perf_counter() - start:.2f} s; "
            f"open it with: uv run rerun {out}"
        )
        return 0
    live_view(episodes, mode)
    if mode is ViewMode.SERVE:
        print("serving over gRPC; connect a viewer with `uv run rerun --connect`; Ctrl-C stops")
        while True:
            time.sleep(1.0)
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    out = require_output("--out", args.out)
    from recorder.reader import episode_files

    files = episode_files(args.episodes, require=True)
    from viewer.completeness import incompleteness
    from viewer.view import load_episodes

    episodes = load_episodes(files)
    from viewer.plot import plot_profiles  # matplotlib: after the inputs are read
    from viewer.profiles import z_profile

    for episode in episodes:
        _warn("plot", episode.path, incompleteness(episode))
    out = plot_profiles([z_profile(e) for e in episodes], out, args.title)
    print(f"wrote {out}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view",
        help="open episodes in Rerun (z force, desired vs executed z, cameras, poses)",
        description="Without --save/--serve/--spawn it spawns a viewer when a display is "
        "present and saves EPISODE_ID.rrd otherwise.",
    )
    p.add_argument("episodes", nargs="*", help="MCAP files or folders; several overlay")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--save", metavar="OUT.rrd", help="write an .rrd file (headless)")
    mode.add_argument("--serve", action="store_true", help="serve over gRPC for a viewer")
    mode.add_argument("--spawn", action="store_true", help="spawn the Rerun viewer")
    p.add_argument(
        "--dataset",
        metavar="ROOT",
        help="a LeRobot dataset root: every scalar column and the videos of --episode "
        "(saved to --save, default ROOTNAME_episode_I.rrd)",
    )
    p.add_argument("--episode", type=int, default=0, help="episode index with --dataset")
    p.add_argument("--repo-id", default="local/vtb", help="repo id with --dataset")
    p.set_defaults(func=_cmd_view)
    p = sub.add_parser("plot", help="draw the z-axis interaction profiles to a PNG")
    p.add_argument("episodes", nargs="+", help="MCAP files or folders; several overlay")
    p.add_argument("--out", required=True, help="PNG file; must not exist")
    p.add_argument("--title", default="", help="figure title")
    p.set_defaults(func=_cmd_plot)
