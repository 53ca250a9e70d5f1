"""How many processes a training computes its gradients on (``core.run.data_parallel``), apart
from the loop so that the command line and the trainers' settings read it without torch."""

from __future__ import annotations

import argparse

from core.errors import ConfigError

LEGACY_PROCESSES = 1
"""The process count of a run whose stored settings name none (trained on one process)."""


def require_processes(processes: int, device: str = "cpu") -> None:
    """A training's process count: a positive whole number, and one alone off the CPU."""
    if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
        raise ConfigError(f"--processes must be a whole number of 1 or more, got {processes!r}")
    if processes > 1 and device != "cpu":
        raise ConfigError(
            f"--processes {processes} splits a batch over CPU processes; on {device} give 1"
        )


def add_processes_flag(parser: argparse.ArgumentParser, default: int | None = None) -> None:
    """``--processes N``; its value stays None when not given (so that ``--resume`` knows),
    and the command takes ``default``, or with None one per core it may use
    (``dataset.torch_threads.training_processes``)."""
    which = "one per core this command may use" if default is None else str(default)
    parser.add_argument(
        "--processes",
        type=int,
        help="processes computing each batch's gradient, a share of the batch and one thread "
        f"each (default {which}; docs/performance.md says which models gain). The count is a "
        "setting of the run: the draws inside the loss, and so the weights, depend on it",
    )
