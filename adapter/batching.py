"""Training batches grouped by chunk: G chunks x S steps each.

The chunk feature z_a is shared by all steps of a chunk, so a batch that draws several steps
per chunk encodes each chunk once (at deployment the adapter also encodes a chunk once and
refines its H steps). Windows are gathered with one fancy index per batch, never stored.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from dataset.residuals.store import ResidualDataset


@dataclass(frozen=True)
class Batch:
    chunks: torch.Tensor
    """(G, H, A) nominal chunks."""
    group: torch.Tensor
    """(B,) which chunk each sample belongs to."""
    forces: torch.Tensor
    """(B, n, F) force windows."""
    step: torch.Tensor
    """(B,) step index k."""
    target: torch.Tensor
    """(B, A) residual targets."""
    contact: torch.Tensor
    """(B,) bool."""
    extra: torch.Tensor | None = None
    """(B, C) an optional per-episode conditioning of each sample (None: the adapter alone)."""

    def to(self, device: str) -> Batch:
        return Batch(
            *(
                t.to(device)
                for t in (
                    self.chunks,
                    self.group,
                    self.forces,
                    self.step,
                    self.target,
                    self.contact,
                )
            ),
            extra=None if self.extra is None else self.extra.to(device),
        )

    def split_rows(self, parts: int) -> list[Batch]:
        """The batch cut into up to ``parts`` batches of whole chunks (a chunk's samples stay
        with it, its ``group`` renumbered), for data-parallel training."""
        g = self.chunks.shape[0]
        shares = []
        for i in range(parts):
            lo, hi = g * i // parts, g * (i + 1) // parts
            if hi == lo:
                continue
            rows = (self.group >= lo) & (self.group < hi)
            shares.append(
                Batch(
                    chunks=self.chunks[lo:hi],
                    group=self.group[rows] - lo,
                    forces=self.forces[rows],
                    step=self.step[rows],
                    target=self.target[rows],
                    contact=self.contact[rows],
                    extra=None if self.extra is None else self.extra[rows],
                )
            )
        return shares


class ChunkBatcher:
    """Draws batches from a :class:`ResidualDataset` with a seeded generator; ``conditioning``
    (episode index -> (C,)) gives every sample its episode's extra input."""

    def __init__(
        self,
        data: ResidualDataset,
        chunks_per_batch: int,
        steps_per_chunk: int,
        seed: int,
        conditioning: dict[int, np.ndarray] | None = None,
    ) -> None:
        self.data = data
        self.conditioning = conditioning
        self.g, self.s = chunks_per_batch, steps_per_chunk
        self.rng = np.random.default_rng(seed)
        self.chunk_ids = np.unique(data.index[:, :2], axis=0)  # (episode, chunk) with samples
        self.n = data.window_size

    def _one(self, episode: int, chunk: int) -> tuple:
        ep = self.data.episodes[episode]
        valid = np.nonzero(np.isfinite(ep.targets[chunk, :, 0]))[0]
        steps = self.rng.choice(valid, size=self.s, replace=len(valid) < self.s)
        frames = ep.start[chunk] + steps
        idx = np.clip(frames[:, None] + np.arange(-self.n + 1, 1)[None, :], 0, None)
        return ep.chunks[chunk], ep.forces[idx], steps, ep.targets[chunk, steps], ep.contact[frames]

    def sample(self) -> Batch:
        picks = self.chunk_ids[self.rng.integers(len(self.chunk_ids), size=self.g)]
        parts = [self._one(int(e), int(c)) for e, c in picks]
        f32 = torch.float32
        extra = None
        if self.conditioning is not None:
            rows = np.stack([self.conditioning[int(e)] for e, _ in picks])
            extra = torch.as_tensor(np.repeat(rows, self.s, axis=0), dtype=f32)
        return Batch(
            chunks=torch.as_tensor(np.stack([p[0] for p in parts]), dtype=f32),
            group=torch.arange(self.g).repeat_interleave(self.s),
            forces=torch.as_tensor(np.concatenate([p[1] for p in parts]), dtype=f32),
            step=torch.as_tensor(np.concatenate([p[2] for p in parts]), dtype=torch.long),
            target=torch.as_tensor(np.concatenate([p[3] for p in parts]), dtype=f32),
            contact=torch.as_tensor(np.concatenate([p[4] for p in parts]), dtype=torch.bool),
            extra=extra,
        )
