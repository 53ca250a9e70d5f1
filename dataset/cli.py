"""Command-line subcommands of the dataset package: ``vtb export`` (and ``vtb residuals``)."""

from __future__ import annotations

import argparse
import sys

from dataset.export import CODECS, export


def _cmd_export(args: argparse.Namespace) -> int:
    report = export(
        args.inputs,
        args.out,
        repo_id=args.repo_id,
        codec=args.codec,
        include_incomplete=args.include_incomplete,
        log=lambda line: print(line, file=sys.stderr),
        progress=not args.quiet,
    )
    print(
        f"{report.root}: added {len(report.added)} episodes ({report.frames} frames), "
        f"skipped {len(report.skipped)} files"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="convert MCAP recordings into a LeRobot v3.0 dataset (offline)",
        description="Builds in a temporary folder beside ROOT and moves it into place after "
        "finalize. An existing ROOT gets only the recordings it does not hold yet. Corrupt "
        "files are skipped with a message; so are incomplete or failed episodes unless "
        "--include-incomplete.",
    )
    p.add_argument("inputs", nargs="+", help="MCAP files or folders")
    p.add_argument("--out", required=True, help="dataset root (created or appended to)")
    p.add_argument("--repo-id", default="local/vtb", help="LeRobot repo id (default local/vtb)")
    p.add_argument("--codec", choices=CODECS, default="h264", help="video codec (default h264)")
    p.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also export incomplete and failed episodes",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_export)
