"""The executor a command asks for (``--executor``, ``--ray-address``, ``--workers``)."""

from __future__ import annotations

import argparse

from core.errors import ConfigError
from core.executors.base import Executor, ExecutorKind
from core.executors.process_pool import ProcessExecutor


def runs_here(executor: Executor) -> bool:
    """Whether a caller should run the jobs itself, one after the other: one local worker."""
    return executor.kind is ExecutorKind.PROCESS and executor.workers == 1


def make_executor(kind: str, workers: int, ray_address: str | None = None) -> Executor:
    """The executor a command asked for; ``--ray-address`` needs ``--executor ray`` and must
    answer now, before the command's first demonstration or trial."""
    kind = ExecutorKind(kind)
    if ray_address is not None and kind is not ExecutorKind.RAY:
        raise ConfigError("--ray-address needs --executor ray")
    if kind is ExecutorKind.RAY:
        from core.executors.ray_tasks import RayExecutor, require_reachable

        require_reachable(ray_address)
        return RayExecutor(workers, ray_address)
    return ProcessExecutor(workers)


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """``--executor`` and ``--ray-address``, the same on every command that fans out."""
    parser.add_argument(
        "--executor",
        choices=[k.value for k in ExecutorKind],
        default=ExecutorKind.PROCESS.value,
        help="process: --workers local processes (default); ray: Ray tasks, on a local Ray "
        "with --workers CPUs or on the cluster at --ray-address",
    )
    parser.add_argument(
        "--ray-address",
        metavar="ADDRESS",
        help="an existing Ray cluster (auto, HOST:PORT or ray://HOST:10001); the output "
        "folder must be one every node sees at the same path",
    )


def executor_of(args: argparse.Namespace) -> Executor:
    """The executor of a command's parsed ``--executor``, ``--ray-address`` and ``--workers``."""
    return make_executor(args.executor, args.workers, args.ray_address)
