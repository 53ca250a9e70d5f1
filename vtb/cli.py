"""The ``vtb`` command: gathers each package's subcommands."""

from __future__ import annotations

import argparse
import sys

import teleop  # noqa: F401  (sets the headless GL backend before mujoco loads)
from adapter import cli as adapter_cli
from dataset import cli as dataset_cli
from recorder import cli as recorder_cli
from study import cli as study_cli
from teleop import cli as teleop_cli
from teleop.errors import VtbError
from viewer import cli as viewer_cli
from vtb import demo


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vtb", description="VT-Bridge Studio: contact-rich demonstrations in simulation."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo.register(sub)
    teleop_cli.register(sub)
    recorder_cli.register(sub)
    viewer_cli.register(sub)
    dataset_cli.register(sub)
    adapter_cli.register(sub)
    study_cli.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except VtbError as exc:
        print(f"vtb {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vtb {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
