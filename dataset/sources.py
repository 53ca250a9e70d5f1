"""Which recording each exported episode came from: ``meta/vtb_sources.json`` in the root.

LeRobot ignores the file; the export reads it to append only recordings not already there.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

from teleop.errors import InputFileError

SOURCES_FILE = "meta/vtb_sources.json"


@dataclass(frozen=True)
class SourceEntry:
    episode_index: int
    episode_id: str
    """The recording's identity (``task_seed``)."""
    file: str
    complete: bool
    success_strict: bool | None


def read_sources(root: Path) -> list[SourceEntry]:
    path = root / SOURCES_FILE
    if not path.exists():
        if (root / "meta/info.json").exists():
            raise InputFileError(path, "missing: the dataset was not made by vtb export")
        return []
    try:
        return [SourceEntry(**row) for row in json.loads(path.read_text())]
    except (ValueError, TypeError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None


def write_sources(root: Path, entries: list[SourceEntry]) -> None:
    path = root / SOURCES_FILE
    path.write_text(json.dumps([asdict(e) for e in entries], indent=1))
