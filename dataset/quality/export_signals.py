"""Episodes' signals from a LeRobot export: its parquet columns only (no video is decoded).

An export holds no hidden parameters, no completion cue, no events and no loose outcome; its
strict outcome comes from ``meta/vtb_sources.json`` while that file is there (lerobot's edit
tools drop it). The disturbance SPEC is not stored, only the injected offset.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from core.errors import InputFileError
from dataset.features import (
    CAPTURE_TIME,
    DISTURBANCE,
    EE_POSE,
    EE_POSE_DESIRED,
    RECORDING_ID,
    WRENCH,
)
from dataset.lerobot_root import require_dataset
from dataset.operator_column import OPERATOR
from dataset.quality.signals import EpisodeSignals, SourceKind
from dataset.sources import read_sources

REQUIRED = (WRENCH, EE_POSE, EE_POSE_DESIRED)
"""The columns every metric needs: the force and the two tool poses."""
INDEX = "episode_index"
TIMESTAMP = "timestamp"


def is_export(path: Path) -> bool:
    return (path / "meta/info.json").is_file()


def _matrix(table, name: str, width: int) -> np.ndarray:
    column = table.column(name).combine_chunks()
    return np.asarray(column.flatten(), dtype=float).reshape(len(column), width)


def _strings(table, name: str) -> list[str]:
    return [v[0] if isinstance(v, list) else v for v in table.column(name).to_pylist()]


def from_export(root: str | Path) -> list[EpisodeSignals]:
    """Every episode of the export at ``root``, in episode order; InputFileError names a
    missing column or an unreadable file before any episode is read."""
    import pyarrow.parquet as pq

    root = Path(root)
    info = require_dataset(root, whole=False)
    features = info.get("features", {})
    missing = [k for k in REQUIRED if k not in features]
    if missing:
        raise InputFileError(
            root, f"export without the force and pose columns {', '.join(missing)}"
        )
    files = sorted((root / "data").glob("*/*.parquet"))
    if not files:
        raise InputFileError(root, "export holds no episodes (no data/*/*.parquet)")
    columns = [INDEX, TIMESTAMP, *REQUIRED]
    columns += [k for k in (CAPTURE_TIME, RECORDING_ID, OPERATOR, DISTURBANCE) if k in features]
    try:
        table = pq.read_table(files, columns=columns)
    except (OSError, ValueError) as exc:
        raise InputFileError(root / "data", f"unreadable ({exc})") from None
    index = np.asarray(table.column(INDEX), dtype=int)
    time = np.asarray(table.column(TIMESTAMP), dtype=float)
    wrench = _matrix(table, WRENCH, 6)
    executed = _matrix(table, EE_POSE, 7)[:, :3]
    desired = _matrix(table, EE_POSE_DESIRED, 7)[:, :3]
    disturbance = _matrix(table, DISTURBANCE, 3) if DISTURBANCE in features else None
    ids = _strings(table, RECORDING_ID) if RECORDING_ID in features else None
    operators = _strings(table, OPERATOR) if OPERATOR in features else None
    try:
        outcome = {e.episode_index: e for e in read_sources(root)}
    except InputFileError:
        outcome = {}
    out = []
    for episode in np.unique(index):
        rows = np.flatnonzero(index == episode)
        rows = rows[np.argsort(time[rows], kind="stable")]
        entry = outcome.get(int(episode))
        offset = disturbance[rows] if disturbance is not None else None
        disturbed = offset is not None and bool(np.any(offset != 0.0))
        t = time[rows] - time[rows[0]]
        out.append(
            EpisodeSignals(
                episode_id=ids[rows[0]] if ids else f"episode_{int(episode)}",
                source=SourceKind.EXPORT,
                file=str(root),
                index=int(episode),
                task=None,
                time=t,
                wrench=wrench[rows],
                desired=desired[rows],
                executed=executed[rows],
                operator=operators[rows[0]] if operators else "unknown",
                strict=entry.success_strict if entry else None,
                loose=None,
                complete=entry.complete if entry else None,
                duration=float(t[-1]) + 1.0 / 30.0,
                disturbance_spec=None if disturbed else "",
                disturbance=offset if disturbed else None,
            )
        )
    return out
