"""The ``vtb`` command: gathers each package's subcommands."""

from __future__ import annotations

import argparse
import os
import signal
import sys

import teleop  # noqa: F401  (sets the headless GL backend before mujoco loads)
from adapter import cli as adapter_cli
from core.errors import Interrupted, VtbError, os_error_text
from core.flags import record_given
from core.output_parents import forget_made, remove_made_if_empty
from dataset import cli as dataset_cli
from dataset.quality import cli as quality_cli
from recorder import cli as recorder_cli
from study import cli as study_cli
from teleop import cli as teleop_cli
from viewer import cli as viewer_cli
from viewer import person_cli
from viewer.gallery import cli as gallery_cli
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
    gallery_cli.register(sub)
    person_cli.extend_teleop(sub.choices["teleop"])
    dataset_cli.register(sub)
    quality_cli.register(sub)
    adapter_cli.register(sub)
    study_cli.register(sub)
    return parser


def _raise_terminated(signum: int, frame: object) -> None:
    raise Interrupted(signum)


def _os_problem(exc: OSError) -> str:
    """One line for an operating-system failure: the file and what went wrong."""
    return f"{exc.filename}: {os_error_text(exc)}" if exc.filename else os_error_text(exc)


SIGPIPE_EXIT = 128 + signal.SIGPIPE
"""The exit status of a command whose reader went away (``vtb tasks | head -1``)."""


def _reader_gone() -> int:
    """Stdout's reader closed the pipe: say nothing more. Later writes, the interpreter's own
    flush at exit included, go to /dev/null instead of raising again (the Python docs' recipe
    for SIGPIPE)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return SIGPIPE_EXIT


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(argv)
    record_given(parser, argv, args)
    # SIGTERM interrupts like Ctrl-C (so cleanup and checkpoints run) instead of killing.
    previous = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
        return code
    except BrokenPipeError:
        return _reader_gone()
    except VtbError as exc:
        remove_made_if_empty()
        print(f"vtb {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        name = getattr(exc, "signal_name", "SIGINT")
        detail = str(exc)
        print(
            f"vtb {args.command}: interrupted ({name})" + (f": {detail}" if detail else ""),
            file=sys.stderr,
        )
        return int(getattr(exc, "exit_code", 130))
    except OSError as exc:  # the environment, not the input: a full disk, a permission
        print(f"vtb {args.command}: error: {_os_problem(exc)}", file=sys.stderr)
        return 2
    finally:
        forget_made()
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
