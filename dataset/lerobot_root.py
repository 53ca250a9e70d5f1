"""Open an exported LeRobot dataset for reading, with one clear error when it is not one."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from core.errors import InputFileError
from dataset.check_root import check_root


def require_dataset(root: str | Path, *, whole: bool = True) -> dict[str, Any]:
    """``root``'s ``meta/info.json``, or one error naming what is wrong; no lerobot import, so
    commands check their dataset before any slow import or work. ``whole`` also checks every
    file (``dataset.check_root``)."""
    root = Path(root)
    if not root.exists():
        raise InputFileError(root, "no such folder")
    info = root / "meta/info.json"
    if not info.is_file():
        raise InputFileError(root, "not a LeRobot dataset (no meta/info.json)")
    try:
        data = json.loads(info.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(info, f"unreadable ({exc})") from None
    if not isinstance(data, dict):
        raise InputFileError(info, "not a LeRobot info record")
    if whole:
        check_root(root, data)
    return data


def open_dataset(root: str | Path, repo_id: str = "local/vtb"):
    """The ``LeRobotDataset`` at ``root`` (videos decoded with PyAV)."""
    require_dataset(root)  # before lerobot loads: a bad or half-written root is refused
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(repo_id, root=Path(root), video_backend="pyav")
