"""A training's batches epoch after epoch, resumable bitwise (``vtb train-backbone --resume``)."""

from __future__ import annotations

import torch

from core.run.random_state import RandomState


class EpochBatches:
    """The loader's batches, epoch after epoch, with where the loop is in its epoch: a
    resumed loop reshuffles the epoch it was in as it was and skips the batches it had drawn,
    then restores torch's global stream (dropout) as it was at the checkpoint."""

    def __init__(self, loader, gen: torch.Generator, random: RandomState | None) -> None:
        self.loader, self.gen, self.random = loader, gen, random
        self.skip = 0 if random is None else random.drawn
        self.epoch, self.drawn = gen.get_state(), self.skip
        self._batches = None

    def next(self) -> dict:
        while True:
            if self._batches is None:
                self.epoch, self.drawn = self.gen.get_state(), 0
                self._batches = iter(self.loader)
            batch = next(self._batches, None)
            if batch is None:
                self._batches = None
                continue
            self.drawn += 1
            if not self.skip:
                return batch
            self.skip -= 1
            if self.random is not None and not self.skip:
                self.random.restore()  # dropout's stream as at the checkpoint

    def state(self) -> RandomState:
        """Every stream now, with the epoch's start and the batches drawn since."""
        return RandomState.capture(self.epoch, drawn=self.drawn)
