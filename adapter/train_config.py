"""The adapter's training settings, apart from the training loop so that the command line
reads its defaults without loading torch."""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.errors import ConfigError, require_positive, require_seed
from core.run.precision import Precision
from core.run.processes import require_processes


@dataclass(frozen=True)
class TrainConfig:
    """Settings of one adapter training (``vtb train-adapter``)."""

    steps: int = 10000
    """About 8-11 minutes on this 2-core CPU at the default batch (128 samples): 15-20
    steps/s on one thread in bfloat16, another training or trials beside it."""
    chunks_per_batch: int = 16
    steps_per_chunk: int = 8
    """Batch size = chunks_per_batch * steps_per_chunk samples."""
    lr: float = 3e-4
    weight_decay: float = 1e-4
    contact_weight: float = 5.0
    val_fraction: float = 0.2
    seed: int = 0
    eval_every: int = 500
    checkpoint_every: int = 500
    device: str = "cpu"
    precision: str = Precision.BFLOAT16.value
    """The dtype the loss is computed in (``core.run.precision``); weights stay float32."""
    processes: int = 1
    """Processes computing each batch's gradient, one thread each (``core.run.data_parallel``):
    the same batch and steps; the draws inside the loss, and so the weights, differ with it."""

    def __post_init__(self) -> None:
        Precision.parse(self.precision)
        require_processes(self.processes, self.device)
        require_positive("--steps", self.steps)
        require_positive("chunks_per_batch", self.chunks_per_batch)
        require_positive("steps_per_chunk", self.steps_per_chunk)
        require_positive("--lr", self.lr)
        require_positive("--contact-weight", self.contact_weight)
        require_positive("eval_every", self.eval_every)
        require_positive("checkpoint_every", self.checkpoint_every)
        require_seed("--seed", self.seed)
        if not (math.isfinite(self.weight_decay) and self.weight_decay >= 0):
            raise ConfigError(f"weight_decay must be 0 or more, got {self.weight_decay}")
        if not 0.0 <= self.val_fraction < 1.0:
            raise ConfigError(f"val_fraction must be in [0, 1), got {self.val_fraction}")
