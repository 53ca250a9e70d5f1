"""Episodes and trials as Ray tasks, on a local Ray or an existing cluster.

Each job is one Ray task reserving one CPU, retried once (``max_retries`` for a worker that
died or a node that went away, ``retry_exceptions`` for an error raised by the job) and then
reported: the jobs that failed twice are raised together as one :class:`JobsFailed` after
the others have finished. Storage: tasks write where the driver says. Each task first enters
the driver's working directory when its node has it, so relative paths mean the same on every
node of a cluster whose shared folder is mounted at the same path; a folder a node does not
see fails that node's job (reported), it is never written somewhere else by accident.
Progress comes per finished job (no streaming). Simplifications: results travel through
Ray's object store (small summaries; the recordings stay files), and a job whose first
attempt renamed its file and then died is reported failed although its file is complete.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from core.errors import ConfigError
from core.executors.base import RETRIES, Executor, ExecutorKind, JobsFailed

J = TypeVar("J")
R = TypeVar("R")

_LOCAL_OBJECT_STORE = 200 * 1024**2
"""bytes: a local Ray's object store; results are small summaries."""

_CONNECT_TIMEOUT = 5.0
"""s to wait for a cluster's address to answer."""

_done_setup: tuple | None = None
"""The setup this worker process ran last (Ray reuses worker processes across tasks)."""


def _run_job(cwd: str, setup: Callable[..., None] | None, setup_args: tuple, fn, job):
    """One task in a Ray worker: the driver's folder, the setup once per process, the job."""
    global _done_setup
    if os.getcwd() != cwd and os.path.isdir(cwd):
        os.chdir(cwd)
    if setup is not None and _done_setup != (setup, setup_args):
        setup(*setup_args)
        _done_setup = (setup, setup_args)
    return fn(job)


def _apply(call: tuple[Callable[..., Any], tuple, dict]) -> Any:
    fn, args, kwargs = call
    return fn(*args, **kwargs)


def _problem(exc: BaseException) -> str:
    """One line for a task's failure: the job's own exception when there is one."""
    cause = getattr(exc, "cause", None) or exc
    lines = str(cause).strip().splitlines()
    return f"{type(cause).__name__}: {lines[0] if lines else ''}"


def require_reachable(address: str | None) -> None:
    """A HOST:PORT that does not answer is refused at once (Ray itself waits minutes)."""
    if address is None or ":" not in address:  # a local Ray, or "auto" (Ray fails fast)
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=_CONNECT_TIMEOUT).close()
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--ray-address {address}: no Ray there ({exc})") from None


class RayExecutor(Executor):
    """Jobs as Ray tasks. Without ``address``: a local Ray with ``workers`` CPUs (reused if
    this process already started one); with it, the cluster there. Ray starts at first use."""

    kind = ExecutorKind.RAY

    def __init__(self, workers: int = 1, address: str | None = None) -> None:
        super().__init__(workers)
        self.address = address
        if address is None:
            # Run by `uv run`, Ray would ship the project to its workers and start them through
            # uv (tens of seconds); a local Ray's workers use this interpreter as they are.
            os.environ.setdefault("RAY_ENABLE_UV_RUN_RUNTIME_ENV", "0")
        import ray

        self._ray = ray
        self._started = False

    def connect(self) -> None:
        """Start or join Ray at first use, so that bad input is refused before."""
        ray, address, workers = self._ray, self.address, self.workers
        if not ray.is_initialized():
            require_reachable(address)
            try:
                if address is None:
                    ray.init(
                        num_cpus=workers,
                        include_dashboard=False,
                        object_store_memory=_LOCAL_OBJECT_STORE,
                        logging_level="warning",
                    )
                else:
                    ray.init(address=address, logging_level="warning")
            except (ConnectionError, ValueError, RuntimeError) as exc:
                where = "a local Ray" if address is None else f"--ray-address {address}"
                raise ConfigError(f"{where}: {_problem(exc)}") from None
            self._started = True

    def map_unordered(
        self,
        fn: Callable[[J], R],
        jobs: Sequence[J],
        *,
        setup: Callable[..., None] | None = None,
        setup_args: tuple = (),
        on_progress: Callable[[float], None] | None = None,
        label: Callable[[J], str] = repr,
    ) -> Iterator[R]:
        self.connect()
        ray = self._ray
        task = ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=True)(_run_job)
        cwd = os.getcwd()
        labels = {task.remote(cwd, setup, setup_args, fn, job): label(job) for job in jobs}
        pending = list(labels)
        failures: list[tuple[str, str]] = []
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayError as exc:
                        failures.append((labels[ref], _problem(exc)))
                        continue
                    yield result
        finally:  # stopped early (an error, Ctrl-C): what still runs leaves .partial files
            for ref in pending:
                ray.cancel(ref, force=True)
        if failures:
            raise JobsFailed(failures)

    def has_gpus(self, gpus: int = 1) -> bool:
        self.connect()
        return self._ray.cluster_resources().get("GPU", 0) >= gpus

    def run(self, fn: Callable[..., R], *args: Any, gpus: int = 0, **kwargs: Any) -> R:
        if not gpus or not self.has_gpus(gpus):
            return fn(*args, **kwargs)
        ray = self._ray
        task = ray.remote(num_cpus=1, num_gpus=gpus, max_retries=RETRIES, retry_exceptions=True)
        ref = task(_run_job).remote(os.getcwd(), None, (), _apply, (fn, args, kwargs))
        try:
            return ray.get(ref)
        except ray.exceptions.RayError as exc:
            raise JobsFailed([(getattr(fn, "__name__", repr(fn)), _problem(exc))]) from None

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()
            self._started = False
