"""Copy a folder whole, or fail with one line naming the first file that could not be
written (``shutil.copytree`` alone reports a list of (source, destination, error) tuples)."""

from __future__ import annotations

import shutil
from pathlib import Path

from core.errors import OutputWriteError


def _copy_file(src: str, dst: str) -> str:
    try:
        return shutil.copy2(src, dst)
    except OSError as exc:  # a full disk, a file-size limit: raised at once, by name
        raise OutputWriteError.of(dst, exc) from None


def copy_tree(src: Path, dst: Path) -> None:
    """``shutil.copytree(src, dst)``; a failure is an ``OutputWriteError`` naming the file
    (what was copied stays: the caller removes ``dst``)."""
    try:
        shutil.copytree(src, dst, copy_function=_copy_file)
    except shutil.Error as exc:  # a folder's own metadata, collected by copytree
        _, where, problem = exc.args[0][0]
        raise OutputWriteError(where, str(problem)) from None
    except OSError as exc:
        raise OutputWriteError.of(exc.filename or dst, exc) from None
