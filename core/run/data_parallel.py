"""Data-parallel training on the CPU: one batch, its gradient computed by P processes at once.

A second torch thread gave these small models little (the embedded ACT 1.06x, the adapter
1.23x, ``benchmarks/train_step.py``): their 128-wide layers leave a thread idle at every
small op. Half a batch on one thread took 0.56 of the whole batch's time, so P processes of
one thread each, each taking 1/P of the batch, do more. Rank 0 is the training itself: it
draws the batch, keeps the optimiser, checkpoints and logs. Each helper rank (a process
spawned here) holds a copy of the model and, every step:

1. receives its share of the batch and the step count from rank 0;
2. computes its share's loss, weighted by the share's part of the batch's mean, and its
   gradient; rank 0 does the same with its own share;
3. sums every rank's gradient and loss into rank 0 (``gloo``'s reduce), where the optimiser
   steps (so the clip and AdamW see the whole batch's gradient);
4. receives the new parameters from rank 0.

For a loss that is a mean over the batch's samples, the summed gradient is the whole batch's
up to rounding (tested). Randomness inside the loss (dropout, the diffusion noise) is drawn by
rank 0 from torch's global generator as before, which its checkpoints keep, and by helper
rank r from a generator reseeded every step from (seed, step, r): a resumed run draws what
the uninterrupted one did. The draws differ from a one-process run's, so a run's process
count is one of its stored training settings.

A helper ignores SIGINT and SIGTERM (rank 0 stops between steps and keeps its checkpoint,
then stops the helpers) and exits when rank 0 does: a closed connection ends its wait. Rank 0
waits for each helper to say it holds the model before the group forms, watching that it is
alive and that no signal came, so a helper that cannot start (a script that trains without an
``if __name__ == "__main__":`` guard, which a spawned process runs again) is one error line,
not a wait; a helper that stops during the training is one too.
"""

from __future__ import annotations

import io
import multiprocessing
import os
import shutil
import signal
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, is_dataclass, replace
from datetime import timedelta
from multiprocessing.connection import Connection
from typing import Any

import torch
import torch.distributed as dist

from core.errors import ConfigError, HelperProcessError
from core.run.loss_precision import autocast
from core.run.precision import Precision

TIMEOUT = timedelta(minutes=30)
"""How long a rank waits on a live peer that says nothing (a helper waits while rank 0
evaluates or checkpoints; a peer that is gone ends the wait at once)."""

POLL = 0.2
"""Seconds between rank 0's looks at its helpers while they start."""


def rows_of(batch: Any) -> int:
    """Samples in a batch: the leading size of its first tensor."""
    for value in _values(batch):
        if isinstance(value, torch.Tensor) and value.dim() > 0:
            return int(value.shape[0])
    raise ConfigError(f"a batch of {type(batch).__name__} has no tensor to split")


def _values(batch: Any) -> list:
    if isinstance(batch, dict):
        return list(batch.values())
    if is_dataclass(batch):
        return [getattr(batch, f.name) for f in fields(batch)]
    if isinstance(batch, tuple | list):
        return list(batch)
    raise ConfigError(f"cannot split a batch of {type(batch).__name__} (dict, tuple, dataclass)")


def _slice(value: Any, rows: int, lo: int, hi: int) -> Any:
    if isinstance(value, torch.Tensor) and value.dim() > 0 and value.shape[0] == rows:
        return value[lo:hi]
    if isinstance(value, list) and len(value) == rows:
        return value[lo:hi]
    return value  # shared by every sample (a scalar, a per-batch setting)


def split_rows(batch: Any, parts: int) -> list[Any]:
    """``batch`` cut into ``parts`` consecutive shares of samples (sizes differing by at most
    one; none empty, so fewer shares when there are fewer samples). A batch type that knows
    better (samples sharing a per-chunk input) has ``split_rows(parts)`` of its own."""
    if hasattr(batch, "split_rows"):
        return batch.split_rows(parts)
    rows = rows_of(batch)
    bounds = [rows * i // parts for i in range(parts + 1)]
    shares = []
    for lo, hi in zip(bounds, bounds[1:], strict=False):
        if hi == lo:
            continue
        if isinstance(batch, dict):
            shares.append({k: _slice(v, rows, lo, hi) for k, v in batch.items()})
        elif is_dataclass(batch):
            shares.append(
                replace(
                    batch,
                    **{f.name: _slice(getattr(batch, f.name), rows, lo, hi) for f in fields(batch)},
                )
            )
        else:
            shares.append(type(batch)(_slice(v, rows, lo, hi) for v in batch))
    return shares


@dataclass(frozen=True)
class Objective:
    """What a loop minimises, in a form a helper process can take (both picklable: top-level
    functions or ``functools.partial`` of them)."""

    loss: Callable[[torch.nn.Module, Any], torch.Tensor]
    """The scalar loss of a model on a batch: a mean over the batch's samples."""
    weight: Callable[[Any], float] = rows_of
    """A batch's size in the mean the loss takes (its samples; a masked mean's count)."""


def helper_seed(seed: int, step: int, rank: int) -> int:
    """The seed of helper ``rank``'s draws at ``step``: one stream per (seed, step, rank)."""
    return (seed * 1_000_003 + step) * 1_009 + rank


def _trainable(model: torch.nn.Module) -> list[torch.nn.Parameter]:
    return [p for p in model.parameters() if p.requires_grad]


def _flat_gradient(params: Sequence[torch.nn.Parameter], loss: torch.Tensor) -> torch.Tensor:
    parts = [
        torch.zeros(p.numel()) if p.grad is None else p.grad.detach().reshape(-1) for p in params
    ]
    return torch.cat([*parts, loss.detach().float().reshape(1)])


class ProcessGroup:
    """Rank 0's side: the helpers, started by :meth:`start`, stopped by :meth:`close`."""

    def __init__(self, processes: int, seed: int, precision: Precision | str) -> None:
        if processes < 2:
            raise ConfigError(f"a process group needs 2 processes or more, got {processes}")
        self.world, self.seed, self.precision = processes, seed, str(precision)
        self._helpers: list[multiprocessing.process.BaseProcess] = []
        self._folder: str | None = None

    def start(self, model: torch.nn.Module, objective: Objective, stop: Callable[[], bool]) -> bool:
        """Spawn the helpers with a copy of ``model`` as it is now and form the group; False
        (and no group) when ``stop()`` turned true while they started."""
        buffer = io.BytesIO()
        torch.save(model, buffer)
        self._folder = tempfile.mkdtemp(prefix="vtb-dp-")
        store = os.path.join(self._folder, "store")
        context = multiprocessing.get_context("spawn")
        pipes = []
        for rank in range(1, self.world):
            receive, send = context.Pipe(duplex=False)
            helper = context.Process(
                target=_serve,
                args=(rank, self.world, store, buffer.getvalue(), objective, self.precision,
                      self.seed, send),
                daemon=True,
                name=f"vtb-train-rank{rank}",
            )  # fmt: skip
            helper.start()
            send.close()
            self._helpers.append(helper)
            pipes.append(receive)
        for rank, (helper, pipe) in enumerate(zip(self._helpers, pipes, strict=True), start=1):
            while not pipe.poll(POLL):
                if stop():
                    return False
                if not helper.is_alive():
                    raise HelperProcessError(
                        f"training helper process {rank} of {self.world} exited with code "
                        f"{helper.exitcode} before it started (a script that trains must guard "
                        "its entry with if __name__ == '__main__'); or train with --processes 1"
                    )
            message = pipe.recv()
            if message != "ready":
                raise HelperProcessError(
                    f"training helper process {rank} of {self.world} could not start: {message}"
                )
        dist.init_process_group(
            "gloo", init_method=f"file://{store}", rank=0, world_size=self.world, timeout=TIMEOUT
        )
        return True

    def step(
        self, model: torch.nn.Module, objective: Objective, batch: Any, step: int
    ) -> torch.Tensor:
        """Fill every trainable parameter's ``grad`` with the whole batch's gradient; returns
        the batch's loss (a 0-d tensor). Rank 0 computes the first share."""
        shares = split_rows(batch, self.world)
        weights = [float(objective.weight(s)) for s in shares]
        total = sum(weights) or 1.0
        for rank in range(1, self.world):
            message = None if rank >= len(shares) else (shares[rank], weights[rank] / total)
            try:
                dist.send_object_list([(step, message)], dst=rank)
            except RuntimeError as exc:
                raise self._gone(step, exc) from None
        with autocast(self.precision):
            loss = objective.loss(model, shares[0]) * (weights[0] / total)
        loss.backward()
        params = _trainable(model)
        flat = _flat_gradient(params, loss)
        try:
            dist.reduce(flat, dst=0)
        except RuntimeError as exc:
            raise self._gone(step, exc) from None
        offset = 0
        for p in params:
            n = p.numel()
            if p.grad is not None:
                p.grad.copy_(flat[offset : offset + n].view_as(p))
            offset += n
        return flat[-1]

    def _gone(self, step: int, exc: RuntimeError) -> HelperProcessError:
        codes = [h.exitcode for h in self._helpers]
        return HelperProcessError(
            f"a training helper process stopped at step {step + 1} (exit codes {codes}: "
            f"{str(exc).splitlines()[0]}); the latest checkpoint is kept, continue with --resume"
        )

    def share_parameters(self, model: torch.nn.Module) -> None:
        """Send the parameters after the optimiser's step to every helper."""
        vector = torch.nn.utils.parameters_to_vector(_trainable(model)).detach()
        try:
            dist.broadcast(vector, src=0)
        except RuntimeError as exc:
            raise self._gone(-1, exc) from None

    def close(self) -> None:
        """Stop the helpers (a stop message, then their end) and leave the group; helpers of a
        group that never formed (a signal while they started) are killed."""
        formed = dist.is_initialized()
        try:
            if formed:
                for rank in range(1, self.world):
                    try:
                        dist.send_object_list([(-1, None)], dst=rank)
                    except RuntimeError:
                        pass  # that helper is gone already
                dist.destroy_process_group()
        finally:
            for helper in self._helpers:
                helper.join(timeout=30 if formed else 0)
                if helper.is_alive():
                    helper.kill()
            self._helpers.clear()
            if self._folder is not None:
                shutil.rmtree(self._folder, ignore_errors=True)
                self._folder = None


def _serve(
    rank: int,
    world: int,
    store: str,
    model_bytes: bytes,
    objective: Objective,
    precision: str,
    seed: int,
    ready: Connection,
) -> None:
    """A helper rank's life: say it holds the model, then wait for a share, send its
    gradient, take the new weights."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    torch.set_num_threads(1)
    try:
        model = torch.load(io.BytesIO(model_bytes), weights_only=False)
    except Exception as exc:  # noqa: BLE001 - whatever it is, rank 0 says it in one line
        ready.send(f"the model did not load ({type(exc).__name__}: {exc})")
        return
    model.train()
    params = _trainable(model)
    # The parameters become views of one buffer, so rank 0's weights are received in place.
    vector = torch.nn.utils.parameters_to_vector(params).detach()
    torch.nn.utils.vector_to_parameters(vector, params)
    ready.send("ready")
    ready.close()
    dist.init_process_group(
        "gloo", init_method=f"file://{store}", rank=rank, world_size=world, timeout=TIMEOUT
    )
    try:
        while True:
            box: list = [None]
            dist.recv_object_list(box, src=0)
            step, message = box[0]
            if step < 0:
                break
            for p in params:
                p.grad = None
            if message is None:  # fewer samples than ranks: this one adds nothing
                loss = torch.zeros(())
            else:
                share, weight = message
                torch.manual_seed(helper_seed(seed, step, rank))
                with autocast(precision):
                    loss = objective.loss(model, share) * weight
                loss.backward()
            dist.reduce(_flat_gradient(params, loss), dst=0)
            dist.broadcast(vector, src=0)
    except RuntimeError:
        pass  # rank 0 is gone: nothing is left to do
    finally:
        if dist.is_initialized():
            dist.destroy_process_group()
