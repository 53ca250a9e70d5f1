"""``vtb inspect``: per-episode quality metrics and outlier flags of recordings or an export."""

from __future__ import annotations

import argparse
from pathlib import Path

from core.errors import ConfigError, require_output

# numpy, pyarrow and the task modules load inside the command, after its flags are checked.


def _cmd_inspect(args: argparse.Namespace) -> int:
    from dataset.quality.outliers import require_iqr
    from dataset.quality.where import parse_where

    require_iqr(args.iqr)
    where = parse_where(args.where) if args.where is not None else None
    for flag, path in (("--json", args.json), ("--csv", args.csv)):
        if path is not None:
            require_output(flag, path)
    if args.delete_command and not (Path(args.data[0]) / "meta/info.json").is_file():
        raise ConfigError("--delete-command needs a LeRobot export as DATA")
    from core.run.atomic_file import write_text_atomic
    from dataset.quality.inspection import inspect_data
    from dataset.quality.render import as_csv, as_json, table
    from dataset.quality.where import matches

    inspection = inspect_data(args.data, args.iqr, args.include_incomplete)
    if where is not None:
        kept = tuple(e for e in inspection.episodes if matches(where, e.row()))
    else:
        kept = tuple(e for e in inspection.episodes if not e.flags)
    if args.delete_command:
        from dataset.quality.edit_command import delete_plan

        keep = {e.metrics.index for e in kept}
        drop = [e.metrics.index for e in inspection.episodes if e.metrics.index not in keep]
        plan = delete_plan(
            args.data[0], drop, len(inspection.episodes), args.repo_id, args.new_root
        )
        print(plan.command())
        return 0
    shown = inspection
    if where is not None:
        if not kept:
            raise ConfigError(f"--where {args.where!r} keeps no episode of {len(shown.episodes)}")
        shown = type(inspection)(kept, inspection.iqr)
    if args.json is not None:
        write_text_atomic(args.json, as_json(shown) + "\n")
    if args.csv is not None:
        write_text_atomic(args.csv, as_csv(shown))
    print(table(shown))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "inspect",
        help="per-episode contact quality of recordings or an export, with outlier flags",
        description="One row per episode: outcome, duration, operator, disturbance, contact "
        "timing, peak force against the task's required force, overshoot, time held at the "
        "completion, force chatter, command jerk, hesitations, reflex events and recoveries. "
        "A metric beyond Q1 - k IQR or Q3 + k IQR is flagged and explained. Recordings are "
        "read without their images; an export's parquet columns only (no video).",
    )
    p.add_argument("data", nargs="+", help="recordings (files or folders) or one export root")
    p.add_argument("--iqr", type=float, default=1.5, help="IQR multiplier k (default 1.5)")
    p.add_argument("--json", metavar="FILE", help="also write every metric as JSON")
    p.add_argument("--csv", metavar="FILE", help="also write every metric as CSV")
    p.add_argument(
        "--where",
        metavar="EXPR",
        help='show only the episodes matching EXPR, e.g. "strict and not flags", '
        '"peak_force < 60" (names: the metrics and flags)',
    )
    p.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also read damaged and unfinished (.partial) recordings",
    )
    p.add_argument(
        "--delete-command",
        action="store_true",
        help="for an export: print the lerobot-edit-dataset command that deletes the flagged "
        "episodes (with --where: those not matching it) into a new root",
    )
    p.add_argument("--repo-id", default="local/vtb", help="repo id with --delete-command")
    p.add_argument(
        "--new-root",
        metavar="DIR",
        help="where --delete-command writes the edited export (default ROOT_curated)",
    )
    p.set_defaults(func=_cmd_inspect)
