"""The embedded backbone's training settings, apart from the training (torch, lerobot) so that
the command line reads its defaults without loading them."""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import require_positive, require_seed
from core.run.precision import Precision


@dataclass(frozen=True)
class BackboneTrainConfig:
    """Settings of one training of the embedded backbone (``vtb train-backbone``)."""

    steps: int = 6000
    """About 8 minutes on this CPU at the default size (measured: 6,000 steps in 459 s, one
    thread, bfloat16)."""
    batch_size: int = 64
    lr: float = 1e-4
    chunk_size: int = 50
    dim_model: int = 128
    heads: int = 4
    feedforward: int = 512
    encoder_layers: int = 2
    seed: int = 0
    checkpoint_every: int = 1000
    """Steps between the checkpoints kept while training (marked unfinished until the last):
    a run killed outright resumes from the latest; SIGINT and SIGTERM save the steps done."""
    with_force: bool = False
    """The force-backbone baseline: the estimated wrench (6) and external joint torques (7)
    join the joint state in ``observation.state`` (21 dims)."""

    precision: str = Precision.BFLOAT16.value
    """The dtype the loss is computed in (``core.run.precision``); weights stay float32."""

    def __post_init__(self) -> None:
        Precision.parse(self.precision)
        require_positive("--steps", self.steps)
        require_positive("--batch-size", self.batch_size)
        require_positive("lr", self.lr)
        for name in ("chunk_size", "dim_model", "heads", "feedforward", "encoder_layers"):
            require_positive(name, getattr(self, name))
        require_positive("checkpoint_every", self.checkpoint_every)
        require_seed("--seed", self.seed)
