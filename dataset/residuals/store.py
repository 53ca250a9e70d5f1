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
Opening a set (``check_residual_set``, and every ``ResidualDataset``) reads the manifest, the
statistics and every episode file's array headers, so a damaged set is refused whole, naming
the file, before any training.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from core.errors import InputFileError

MANIFEST = "manifest.json"
STATS = "stats.json"
ARRAYS = ("chunks", "start", "targets", "forces", "contact")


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
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
            raise InputFileError(path, f"unreadable residual episode ({exc})") from None

    def window(self, frame: int, n: int) -> np.ndarray:
        """The n force readings ending at ``frame``; before the start, the first reading."""
        idx = np.clip(np.arange(frame - n + 1, frame + 1), 0, None)
        return self.forces[idx]


def read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (FileNotFoundError, NotADirectoryError):
        raise InputFileError(path, "missing: not a residual dataset") from None
    except (ValueError, OSError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None
    if not isinstance(data, dict):
        raise InputFileError(path, "not a JSON object")
    return data


def _array_shapes(path: Path) -> dict[str, tuple[int, ...]]:
    """The shape of each array in an episode file, from its headers (no data is decompressed)."""
    shapes = {}
    try:
        with zipfile.ZipFile(path) as zf:
            for key in ARRAYS:
                with zf.open(f"{key}.npy") as f:
                    version = np.lib.format.read_magic(f)
                    read = (
                        np.lib.format.read_array_header_1_0
                        if version == (1, 0)
                        else np.lib.format.read_array_header_2_0
                    )
                    shapes[key] = tuple(read(f)[0])
    except FileNotFoundError:
        raise InputFileError(path, "missing episode file") from None
    except KeyError as exc:
        raise InputFileError(path, f"not a residual episode (no {exc})") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
        raise InputFileError(path, f"truncated or damaged episode file ({exc})") from None
    return shapes


def _episode_problem(shapes: dict[str, tuple[int, ...]], horizon: int, dims: tuple[int, int]):
    chunks, forces = shapes["chunks"], shapes["forces"]
    if len(chunks) != 3 or chunks[1:] != (horizon, dims[0]):
        return f"chunks of shape {chunks}, expected (C, {horizon}, {dims[0]})"
    if shapes["targets"] != chunks or shapes["start"] != chunks[:1]:
        return f"targets {shapes['targets']} and start {shapes['start']} do not match {chunks}"
    if len(forces) != 2 or forces[1] != dims[1] or shapes["contact"] != forces[:1]:
        return f"forces {forces} and contact {shapes['contact']}, expected (N, {dims[1]}), (N,)"
    return None


def check_residual_set(root: str | Path) -> tuple[dict, dict]:
    """(manifest, stats) of the residual set at ``root``, after checking the two files and
    every episode file's headers against the manifest's counts and sizes."""
    root = Path(root)
    manifest = read_json(root / MANIFEST)
    stats = read_json(root / STATS)
    try:
        count = int(manifest["counts"]["episodes"])
        horizon = int(manifest["config"]["horizon"])
        int(manifest["config"]["window"])
        dims = (len(manifest["action_names"]), len(manifest["force_names"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(root / MANIFEST, f"not a residual manifest (no {exc})") from None
    if count < 1:
        raise InputFileError(root / MANIFEST, "lists no episodes")
    try:
        sizes = {
            "chunk": len(stats["chunk"]["mean"]),
            "forces": len(stats["forces"]["mean"]),
            "target_abs_p99_contact": len(stats["target_abs_p99_contact"]),
        }
    except (KeyError, TypeError) as exc:
        raise InputFileError(root / STATS, f"not residual statistics (no {exc})") from None
    expected = {"chunk": dims[0], "forces": dims[1], "target_abs_p99_contact": dims[0]}
    if sizes != expected:
        raise InputFileError(root / STATS, f"sizes {sizes}, the manifest says {expected}")
    for i in range(count):
        path = root / "episodes" / f"{i:06d}.npz"
        problem = _episode_problem(_array_shapes(path), horizon, dims)
        if problem:
            raise InputFileError(path, problem)
    return manifest, stats


@dataclass(frozen=True)
class ResidualSets:
    """Several residual sets read as one (``dataset.residuals.union.open_residual_sets``)."""

    roots: tuple[Path, ...]
    manifest: dict
    """The first set's identity, with every set's source and the summed counts."""
    stats: dict
    """Recomputed over the episodes of all the sets."""
    files: tuple[Path, ...]
    """Episode file of each global episode index: the first set's, then the next's, ..."""


class ResidualDataset(torch.utils.data.Dataset):
    """Samples of a residual dataset (or of :class:`ResidualSets` as one); ``episodes``
    selects a split by (global) episode index."""

    def __init__(self, root: str | Path | ResidualSets, episodes: list[int] | None = None) -> None:
        if isinstance(root, ResidualSets):
            self.root = root.roots[0]
            self.manifest, self.stats = root.manifest, root.stats
            files = list(root.files)
        else:
            self.root = Path(root)
            self.manifest, self.stats = check_residual_set(self.root)
            count = int(self.manifest["counts"]["episodes"])
            files = [self.root / "episodes" / f"{i:06d}.npz" for i in range(count)]
        self.window_size = int(self.manifest["config"]["window"])
        chosen = list(range(len(files))) if episodes is None else list(episodes)
        self.episodes = {i: ResidualEpisode.load(files[i]) for i in chosen}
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
