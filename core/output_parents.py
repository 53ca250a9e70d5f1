"""Outputs make their parent folders, as ``git clone`` and ``lerobot-record`` do; a command
refused afterwards takes back the folders it made that are still empty."""

from __future__ import annotations

from pathlib import Path

_made: list[Path] = []
"""Folders this process made for outputs, outermost first."""


def make_parents(path: Path) -> None:
    """Create the missing folders above ``path`` (the caller checked none of them is a file
    and the nearest that exists is writable)."""
    missing = [p for p in path.parents if not p.exists()]
    for folder in reversed(missing):
        folder.mkdir()
        _made.append(folder)


def remove_made_if_empty() -> None:
    """Remove the folders :func:`make_parents` made that are still empty, innermost first:
    a refusal leaves the tree as it found it."""
    while _made:
        folder = _made.pop()
        try:
            folder.rmdir()
        except OSError:  # it holds something now, or is gone already
            pass


def forget_made() -> None:
    """The command finished: the folders it made are its outputs' now."""
    _made.clear()
