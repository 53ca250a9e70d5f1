"""The VLA-Touch-style baseline on the follower: the slow-fast policy without an adapter,
whose every chunk is refined once by the chunk refiner from the force reading at its start."""

from __future__ import annotations

import numpy as np
import torch

from adapter.policy import SlowFastPolicy
from dataset.backbone import Backbone
from study.training.refiner import ChunkRefiner


class RefinerPolicy(SlowFastPolicy):
    def __init__(self, backbone: Backbone, refiner: ChunkRefiner, **kwargs) -> None:
        super().__init__(backbone, None, **kwargs)
        self.refiner = refiner

    def prepare_chunk(self, chunk: np.ndarray) -> np.ndarray:
        a0 = torch.as_tensor(chunk[None], dtype=torch.float32)
        force = torch.as_tensor(self.forces[-1][None], dtype=torch.float32)
        return self.refiner.refine(a0, force)[0].numpy().astype(float)
