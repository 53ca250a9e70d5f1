"""The one naming rule for outputs still being written: ``NAME`` is built as
``NAME.partial`` beside it and renamed when whole, so an unfinished output never looks
finished. Recordings, evaluation files, checkpoints, figures and views all follow it."""

from __future__ import annotations

from pathlib import Path

PARTIAL_SUFFIX = ".partial"


def partial_path(path: Path) -> Path:
    """Where ``path`` is written until it is complete: ``NAME.partial`` in the same folder."""
    return path.with_name(path.name + PARTIAL_SUFFIX)
