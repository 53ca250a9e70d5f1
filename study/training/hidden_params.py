"""The hidden contact parameters of a residual set's episodes: PRIVILEGED, for a bound only.

A residual set is built from a LeRobot export whose ``meta/vtb_sources.json`` maps each
episode to its source recording; the recording's ``episode_start`` header holds the hidden
parameters its task drew (``teleop/tasks/*.py``, ``sample()``). ``RES/hidden.json`` keeps them
per residual episode, in one fixed order of names:

    {"privileged": true, "task": ..., "names": [...], "episodes": {"0": [...], ...}}

No policy reads this file except the privileged-residual bound
(``study.training.privileged_adapter``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import ConfigError, InputFileError
from dataset.residuals.store import MANIFEST, read_json
from dataset.sources import read_sources
from recorder.reader import read_episode

HIDDEN_FILE = "hidden.json"


@dataclass(frozen=True)
class HiddenTable:
    """Hidden parameters by residual-set episode index."""

    task: str
    names: tuple[str, ...]
    """Parameter names, in the order of every vector (the task's ``sample()`` order)."""
    episodes: dict[int, np.ndarray]
    """Episode index -> (P,) values in the task's units (N, m, ...)."""

    def vector(self, hidden: dict[str, float]) -> np.ndarray:
        """(P,) from one episode's hidden parameters; every name must be there."""
        missing = [n for n in self.names if n not in hidden]
        if missing:
            raise ConfigError(f"hidden parameters {missing} missing (have {sorted(hidden)})")
        return np.array([float(hidden[n]) for n in self.names])

    def save(self, path: Path) -> None:
        data = {
            "privileged": True,
            "task": self.task,
            "names": list(self.names),
            "episodes": {str(i): v.tolist() for i, v in sorted(self.episodes.items())},
        }
        path.write_text(json.dumps(data, indent=1))

    @staticmethod
    def load(path: Path) -> HiddenTable:
        try:
            data = json.loads(Path(path).read_text())
            names = tuple(data["names"])
            episodes = {int(i): np.asarray(v, dtype=float) for i, v in data["episodes"].items()}
            task = str(data["task"])
        except FileNotFoundError:
            raise InputFileError(path, "missing: no hidden-parameter table") from None
        except (ValueError, KeyError, TypeError) as exc:
            raise InputFileError(path, f"unreadable hidden-parameter table ({exc})") from None
        if any(v.shape != (len(names),) for v in episodes.values()):
            raise InputFileError(path, f"every episode needs {len(names)} values")
        return HiddenTable(task, names, episodes)


def build_hidden_table(residuals: str | Path) -> HiddenTable:
    """Read every source recording of the residual set's episodes for its hidden parameters."""
    residuals = Path(residuals)
    manifest = read_json(residuals / MANIFEST)
    root = Path(manifest["source"]["root"])
    sources = {s.episode_index: s for s in read_sources(root)}
    count = int(manifest["counts"]["episodes"])
    names: tuple[str, ...] | None = None
    task = ""
    episodes: dict[int, np.ndarray] = {}
    for i in range(count):
        source = sources.get(i)
        if source is None:
            raise InputFileError(root, f"no source recording listed for episode {i}")
        if not source.file:
            raise InputFileError(root, f"episode {i}'s source recording is not known (edited?)")
        path = Path(source.file)
        if not path.exists():
            raise InputFileError(
                path, f"missing: the recording of episode {i} holds its hidden parameters"
            )
        header = read_episode(path, images=False).header
        if header is None or header.episode_id != source.episode_id:
            raise InputFileError(path, f"not the recording {source.episode_id} of episode {i}")
        if names is None:
            names, task = tuple(header.hidden), header.task
        elif tuple(header.hidden) != names:
            raise InputFileError(path, f"hidden parameters {list(header.hidden)}, not {names}")
        episodes[i] = np.array([float(header.hidden[n]) for n in names])
    if names is None:
        raise InputFileError(residuals, "has no episodes")
    return HiddenTable(task, names, episodes)


def hidden_table(residuals: str | Path) -> HiddenTable:
    """``RES/hidden.json``, built from the recordings and written there when missing."""
    path = Path(residuals) / HIDDEN_FILE
    if path.exists():
        return HiddenTable.load(path)
    table = build_hidden_table(residuals)
    table.save(path)
    return table
