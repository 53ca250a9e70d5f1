"""Whether an output a setting asks for can fit on its disk, checked before any work so that a
count past what the disk holds is refused by name instead of filling the disk mid-run."""

from __future__ import annotations

import shutil
from pathlib import Path

from core.errors import ConfigError
from core.memory import human_bytes


def free_bytes(path: Path) -> int:
    """bytes free to this user on the disk ``path`` is on (the nearest folder that exists)."""
    where = next(p for p in (path, *path.parents) if p.exists())
    return shutil.disk_usage(where).free


def require_room(setting: str, path: Path, nbytes: int) -> None:
    """Refuse ``setting`` when the ``nbytes`` it writes under ``path`` exceed the disk's free
    space now."""
    free = free_bytes(path)
    if nbytes > free:
        raise ConfigError(
            f"{setting} needs at least {human_bytes(nbytes)} under {path}, more than the "
            f"{human_bytes(free)} free on its disk"
        )
