"""On-disk layout of a residual dataset, and the loader used for training.

RES/manifest.json   backbone id, target, space, source, counts, names, config
RES/stats.json      per-dimension statistics for normalisation and the residual bound
RES/episodes/NNNNNN.npz, one per episode, each holding the series once:
    chunks  (C, H, D) nominal chunks in the residual space
    start   (C,)      frame of each chunk's step 0 (observation frame + latency)
    targets (C, H, D) residual targets, zero off contact, NaN where the step runs past the end
    forces  (N, F)    force series (external joint torques or the wrench)
    contact (N,)      contact flags from the estimated force
Samples are (episode, chunk, step) indices; windows are sliced on the fly, never stored.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from teleop.errors import InputFileError

MANIFEST = "manifest.json"
STATS = "stats.json"


@dataclass(frozen=True)
class ResidualEpisode:
    chunks: np.ndarray
    start: np.ndarray
    targets: np.ndarray
    forces: np.ndarray
    contact: np.ndarray

    def save(self, path: Path) -> None:
        np.savez_compressed(
            path,
            chunks=self.chunks,
            start=self.start,
            targets=self.targets,
            forces=self.forces,
            contact=self.contact,
        )

    @staticmethod
    def load(path: Path) -> ResidualEpisode:
        try:
            with np.load(path) as z:
                return ResidualEpisode(
                    z["chunks"], z["start"], z["targets"], z["forces"], z["contact"]
                )
        except (OSError, KeyError, ValueError) as exc:
            raise InputFileError(path, f"unreadable residual episode ({exc})") from None

    def window(self, frame: int, n: int) -> np.ndarray:
        """The n force readings ending at ``frame``; before the start, the first reading."""
        idx = np.clip(np.arange(frame - n + 1, frame + 1), 0, None)
        return self.forces[idx]


def read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise InputFileError(path, "missing: not a residual dataset") from None
    except ValueError as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None


class ResidualDataset(torch.utils.data.Dataset):
    """Samples of a residual dataset; ``episodes`` selects a split by episode index."""

    def __init__(self, root: str | Path, episodes: list[int] | None = None) -> None:
        self.root = Path(root)
        self.manifest = read_json(self.root / MANIFEST)
        self.stats = read_json(self.root / STATS)
        self.window_size = int(self.manifest["config"]["window"])
        count = int(self.manifest["counts"]["episodes"])
        chosen = list(range(count)) if episodes is None else list(episodes)
        self.episodes = {
            i: ResidualEpisode.load(self.root / "episodes" / f"{i:06d}.npz") for i in chosen
        }
        index = []
        for i, ep in self.episodes.items():
            c, k = np.nonzero(np.isfinite(ep.targets[..., 0]))
            index.append(np.column_stack([np.full(len(c), i), c, k]))
        self.index = np.concatenate(index) if index else np.zeros((0, 3), dtype=int)

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        e, c, k = (int(v) for v in self.index[i])
        ep = self.episodes[e]
        frame = int(ep.start[c]) + k
        return {
            "chunk": torch.as_tensor(ep.chunks[c], dtype=torch.float32),
            "forces": torch.as_tensor(ep.window(frame, self.window_size), dtype=torch.float32),
            "step": torch.tensor(k),
            "target": torch.as_tensor(ep.targets[c, k], dtype=torch.float32),
            "contact": torch.tensor(bool(ep.contact[frame])),
            "episode": torch.tensor(e),
        }
