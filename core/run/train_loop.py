"""One training loop for every trainer (backbone, adapter, refiner, privileged adapter).

Each trainer says how to draw a batch and compute its loss, and what to do after a step
(evaluate, checkpoint, log); the loop owns what they share, and so every speed-up lands once:

- the optimiser: AdamW with the fused kernel (one pass over all parameters instead of a
  dozen small ops per tensor);
- the precision: the loss is computed under ``torch.autocast`` in bfloat16 where asked (the
  default); the weights, the gradients and the optimiser stay float32, and so does every
  checkpoint. On this CPU (native bfloat16, AVX512-BF16) a one-thread step took 0.68 of its
  float32 time for the embedded ACT and 0.69 for the adapter (``benchmarks/train_step.py``);
- the step itself: zero the gradients, backward, clip the gradient norm, step;
- data parallelism: with ``processes`` above one, each batch's gradient is computed by that
  many one-thread processes, a share each (``core.run.data_parallel``);
- the stop between steps on SIGINT or SIGTERM (``core.run.interrupt_guard``) and the bar.

The loop is deterministic: the same seed and data give the same weights on one machine.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import torch
from tqdm import tqdm

from core.run.data_parallel import Objective, ProcessGroup
from core.run.interrupt_guard import InterruptGuard
from core.run.loss_precision import autocast
from core.run.precision import Precision


def make_optimizer(
    parameters: Iterable[torch.nn.Parameter], lr: float, weight_decay: float, device: str = "cpu"
) -> torch.optim.AdamW:
    """AdamW with the fused kernel on the CPU and on CUDA; its state dict is the plain
    AdamW's, so checkpoints load either way."""
    fused = torch.device(device).type in ("cpu", "cuda")
    return torch.optim.AdamW(parameters, lr=lr, weight_decay=weight_decay, fused=fused)


@dataclass(frozen=True)
class LoopSettings:
    """How a trainer's loop runs: how far, in what precision, and what it shows."""

    steps: int
    """Optimiser steps in all (a resumed loop starts at its checkpoint's)."""
    clip: float
    """Gradient-norm clip (L2, over all parameters)."""
    precision: Precision = Precision.BFLOAT16
    device: str = "cpu"
    desc: str = "train"
    """The progress bar's label (the command's name)."""
    progress: bool = True
    processes: int = 1
    """Processes computing each batch's gradient (one thread each when above one)."""
    seed: int = 0
    """The seed of the helper processes' draws (``core.run.data_parallel.helper_seed``)."""


class TrainLoop:
    """Draws a batch with ``draw()``, takes an optimiser step on ``objective``'s loss, until
    ``steps`` or a signal.

    The loss is computed here under the loop's precision (on ``processes`` processes, a share
    of the batch each, when asked); ``after(step, loss)`` runs after each step with the step
    count done and the loss as a float.
    """

    def __init__(
        self,
        settings: LoopSettings,
        model: torch.nn.Module,
        optimizer: torch.optim.Optimizer,
        guard: InterruptGuard,
    ) -> None:
        self.settings = settings
        self.model = model
        self.optimizer = optimizer
        self.guard = guard
        self._group: ProcessGroup | None = None

    def step(self, draw: Callable[[], Any], objective: Objective, step: int) -> float:
        """Optimiser step number ``step + 1``; returns its loss."""
        s = self.settings
        self.optimizer.zero_grad(set_to_none=True)
        if self._group is None:
            with autocast(s.precision, s.device):
                loss = objective.loss(self.model, draw())
            loss.backward()
        else:
            loss = self._group.step(self.model, objective, draw(), step)
        torch.nn.utils.clip_grad_norm_(self.model.parameters(), s.clip)
        self.optimizer.step()
        if self._group is not None:
            self._group.share_parameters(self.model)
        return float(loss.detach())

    def run(
        self,
        start: int,
        draw: Callable[[], Any],
        objective: Objective,
        after: Callable[[int, float], None] = lambda step, loss: None,
    ) -> tuple[int, float]:
        """Steps from ``start`` on; returns (steps done, the last loss; NaN if none ran)."""
        s = self.settings
        step, loss_value = start, float("nan")
        self.model.train()
        threads = torch.get_num_threads()
        if s.processes > 1 and start < s.steps:
            torch.set_num_threads(1)
            self._group = ProcessGroup(s.processes, s.seed, s.precision)
        bar = tqdm(total=s.steps, initial=start, desc=s.desc, disable=not s.progress)
        try:
            if self._group is not None and not self._group.start(
                self.model, objective, lambda: self.guard.signum is not None
            ):
                return step, loss_value
            while step < s.steps and self.guard.signum is None:
                loss_value = self.step(draw, objective, step)
                step += 1
                bar.update(1)
                after(step, loss_value)
                bar.set_postfix_str(f"loss={loss_value:.4f}", refresh=False)
        finally:
            bar.close()
            if self._group is not None:
                self._group.close()
                self._group = None
                torch.set_num_threads(threads)
        return step, loss_value
