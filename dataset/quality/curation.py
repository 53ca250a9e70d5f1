"""Curating an export: leave out the recordings an exclusion list names or that fail a
``--where`` expression, each with the reason in words (for the export's provenance).

The flags ``--where`` sees are computed over every readable recording given to the export, as
``vtb inspect --include-incomplete`` would show them; unreadable files are the export's to
report.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from core.errors import ConfigError, InputFileError
from dataset.quality.inspection import inspect_signals
from dataset.quality.outliers import DEFAULT_IQR
from dataset.quality.recording_signals import from_recording
from dataset.quality.where import Node, matches, names_in, parse_where
from dataset.sources import ExcludedEntry


@dataclass(frozen=True)
class Curation:
    """What to leave out: parsed and checked before any recording is read."""

    where: Node | None = None
    where_text: str = ""
    exclude: dict[str, str] | None = None
    """episode id -> the reason given in the exclusion file."""
    exclude_file: str = ""
    iqr: float = DEFAULT_IQR

    @property
    def active(self) -> bool:
        return self.where is not None or bool(self.exclude)


def read_exclude_file(path: str | Path) -> dict[str, str]:
    """``EPISODE_ID [reason...]`` per line; blank lines and ``#`` comments are skipped."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputFileError(path, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None
    out: dict[str, str] = {}
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            episode, _, reason = line.partition(" ")
            out[episode] = reason.strip()
    if not out:
        raise InputFileError(path, "lists no episode (one EPISODE_ID per line)")
    return out


def curation(
    where: str | None = None, exclude: str | Path | None = None, iqr: float = DEFAULT_IQR
) -> Curation:
    """The checked curation of ``vtb export``'s flags; an empty one when neither is given."""
    node = parse_where(where) if where is not None else None
    listed = read_exclude_file(exclude) if exclude is not None else None
    return Curation(node, where or "", listed, str(exclude or ""), iqr)


def _values(node: Node, row: dict[str, object]) -> str:
    parts = []
    for name in names_in(node):
        value = row[name]
        if isinstance(value, tuple):
            value = ", ".join(value) or "none"
        parts.append(f"{name}={value}")
    return "; ".join(parts)


def curate(
    chosen: list[Path], all_files: list[Path], cur: Curation
) -> tuple[list[Path], list[ExcludedEntry]]:
    """Split ``chosen`` into the kept recordings and the left-out ones with reasons."""
    signals, by_path = [], {}
    for path in all_files:
        try:
            s = from_recording(path)
        except InputFileError:
            continue
        by_path[path] = len(signals)
        signals.append(s)
    inspection = inspect_signals(signals, cur.iqr)
    if cur.exclude:
        known = {s.episode_id for s in signals}
        unknown = sorted(set(cur.exclude) - known)
        if unknown:
            raise ConfigError(
                f"--exclude {cur.exclude_file}: {unknown[0]} is not among the recordings given"
                + (f" (and {len(unknown) - 1} more)" if len(unknown) > 1 else "")
            )
    kept, left = [], []
    for path in chosen:
        e = inspection.episodes[by_path[path]]
        episode_id = e.metrics.episode_id
        if cur.exclude and episode_id in cur.exclude:
            note = cur.exclude[episode_id]
            reason = f"listed in {cur.exclude_file}" + (f": {note}" if note else "")
            left.append(ExcludedEntry(episode_id, str(path), reason))
        elif cur.where is not None and not matches(cur.where, e.row()):
            reason = f"fails --where {cur.where_text!r} ({_values(cur.where, e.row())})"
            left.append(ExcludedEntry(episode_id, str(path), reason))
        else:
            kept.append(path)
    return kept, left
