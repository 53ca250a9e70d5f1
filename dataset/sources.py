"""Which recording each exported episode came from.

The authority is the per-frame ``recording_id`` column in the data files, which lerobot's edit
tools keep (they renumber episodes and drop extra files in ``meta/``). ``meta/vtb_sources.json``
adds what the column does not hold (the file, completeness, success) for the episodes the last
``vtb export`` wrote; LeRobot ignores it. Exports older than the column are read from it alone.

The listing also keeps, under ``excluded``, the recordings a curated export left out
(``vtb export --where/--exclude``) and why, across appends.

The listing stores each file relative to the dataset root (``{"paths": "root", "episodes":
[...]}``), so a command run from any folder, or a root moved with its recordings, finds them;
a listing from before (a bare list) holds them as given to the export and is read as such.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from core.errors import InputFileError
from dataset.features import RECORDING_ID

SOURCES_FILE = "meta/vtb_sources.json"
RELATIVE_TO_ROOT = "root"
"""The listing's ``paths``: files stored relative to the dataset root."""


@dataclass(frozen=True)
class SourceEntry:
    episode_index: int
    episode_id: str
    """The recording's identity (``task_seed``)."""
    file: str
    """The MCAP file it was exported from (usable from the current folder: absolute, or as
    the export was given it in a listing from before); empty when only the data column is
    left."""
    complete: bool | None
    success_strict: bool | None
    digest: str | None = None
    """The recording's content digest (``recorder.content_digest``), so that another recording
    under the same id is told apart on an append; None in listings from before it."""


@dataclass(frozen=True)
class ExcludedEntry:
    """A recording a curated export left out."""

    episode_id: str
    file: str
    reason: str
    """In words: the filter it failed, with the values it read, or the exclusion list."""


def recording_ids(root: Path) -> dict[int, str] | None:
    """episode_index -> recording id from the data column; None if the dataset has none."""
    import pyarrow.parquet as pq

    info = json.loads((root / "meta/info.json").read_text())
    if RECORDING_ID not in info.get("features", {}):
        return None
    files = sorted((root / "data").glob("*/*.parquet"))
    try:
        table = pq.read_table(files, columns=["episode_index", RECORDING_ID]) if files else None
    except (OSError, ValueError) as exc:
        raise InputFileError(root / "data", f"unreadable {RECORDING_ID} column ({exc})") from None
    out: dict[int, str] = {}
    if table is not None:
        for index, rid in zip(
            table.column("episode_index").to_pylist(),
            table.column(RECORDING_ID).to_pylist(),
            strict=True,
        ):
            if out.setdefault(int(index), rid) != rid:
                raise InputFileError(root, f"episode {index} mixes recordings {out[index]}, {rid}")
    return out


def _listed(root: Path) -> list[SourceEntry] | None:
    path = root / SOURCES_FILE
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
        if isinstance(data, list):  # a listing from before: files as the export was given them
            return [SourceEntry(**row) for row in data]
        if data.get("paths") != RELATIVE_TO_ROOT:
            raise ValueError(f"paths {data.get('paths')!r}, expected {RELATIVE_TO_ROOT!r}")
        rows = [SourceEntry(**row) for row in data["episodes"]]
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None
    base = root.resolve()
    return [replace(e, file=os.path.normpath(base / e.file)) if e.file else e for e in rows]


def read_sources(root: Path) -> list[SourceEntry]:
    """One entry per episode, in episode order; [] when ``root`` is not a dataset yet."""
    if not (root / "meta/info.json").exists():
        return []
    listed = _listed(root)
    ids = recording_ids(root)
    if ids is None:
        if listed is None:
            raise InputFileError(
                root / SOURCES_FILE, "missing: the dataset was not made by vtb export"
            )
        return listed
    details = {e.episode_id: e for e in listed or []}
    out = []
    for index in sorted(ids):
        known = details.get(ids[index])
        if known is None:
            out.append(SourceEntry(index, ids[index], "", None, None))
        else:
            out.append(replace(known, episode_index=index))
    return out


def read_excluded(root: Path) -> list[ExcludedEntry]:
    """The recordings curated exports into ``root`` left out; [] when none or no listing."""
    path = root / SOURCES_FILE
    if not path.exists():
        return []
    try:
        data = json.loads(path.read_text())
        rows = data.get("excluded", []) if isinstance(data, dict) else []
        entries = [ExcludedEntry(**row) for row in rows]
    except (ValueError, TypeError, AttributeError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None
    base = root.resolve()
    return [replace(e, file=os.path.normpath(base / e.file)) if e.file else e for e in entries]


def write_sources(
    root: Path,
    entries: list[SourceEntry],
    final: Path | None = None,
    excluded: list[ExcludedEntry] | tuple[ExcludedEntry, ...] = (),
) -> None:
    """Write the listing into ``root``, each file relative to ``final`` (where the dataset
    will live, when it is built elsewhere first; default ``root``); ``excluded``: the
    recordings curation left out."""
    base = (final or root).resolve()

    def relative(e):
        return replace(e, file=os.path.relpath(Path(e.file).resolve(), base)) if e.file else e

    rows = [asdict(relative(e)) for e in entries]
    data = {"paths": RELATIVE_TO_ROOT, "episodes": rows}
    if excluded:
        data["excluded"] = [asdict(relative(e)) for e in excluded]
    (root / SOURCES_FILE).write_text(json.dumps(data, indent=1))
