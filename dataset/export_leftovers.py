"""The folders an export keeps beside ROOT while it works, and what a killed export left.

``vtb export`` builds in ``.ROOT.export-PID`` and, when appending, moves the old ROOT aside to
``.ROOT.old-PID`` for the instant the new one moves in. A kill leaves one of them behind. The
next export into ROOT reports each and cleans it up, before any work: a half-built folder is
removed (ROOT was never touched), an old ROOT is removed when ROOT exists and moved back when a
kill came between the two renames. While the process that owns such a folder still runs,
another export into ROOT is refused.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from pathlib import Path

from core.errors import ConfigError

BUILDING = "export"
"""``.ROOT.export-PID``: a dataset being built."""
REPLACED = "old"
"""``.ROOT.old-PID``: the previous ROOT while the new one moves in."""


def work_folder(root: Path, kind: str, pid: int | None = None) -> Path:
    """Where this process (or ``pid``) keeps ``kind`` for ``root``."""
    return root.parent / f".{root.name}.{kind}-{os.getpid() if pid is None else pid}"


def _owner(path: Path) -> int | None:
    try:
        return int(path.name.rsplit("-", 1)[1])
    except (IndexError, ValueError):
        return None


def _running(pid: int | None) -> bool:
    if pid is None or pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def _found(root: Path, kind: str) -> list[Path]:
    return sorted(root.parent.glob(f".{root.name}.{kind}-*"))


def clean_leftovers(root: Path, log: Callable[[str], None]) -> None:
    """Report and clean what killed exports into ``root`` left (see the module doc)."""
    building, replaced = _found(root, BUILDING), _found(root, REPLACED)
    for path in building + replaced:
        if _running(pid := _owner(path)):
            raise ConfigError(
                f"--out {root}: another export into it is running (pid {pid}, using {path}); "
                f"wait for it, or remove {path} if no export is running"
            )
    for path in replaced:
        if not root.exists():
            path.rename(root)
            log(f"{root}: moved back from {path}, left by an export killed while replacing it")
        else:
            shutil.rmtree(path)
            log(f"removed {path}: the replaced {root.name}, left by an export killed after it")
    for path in building:
        shutil.rmtree(path)
        log(
            f"removed {path}: a half-built dataset left by an interrupted export ({root} as it was)"
        )
