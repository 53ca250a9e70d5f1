"""Open an exported LeRobot dataset for reading, with one clear error when it is not one."""

from __future__ import annotations

from pathlib import Path

from teleop.errors import InputFileError


def open_dataset(root: str | Path, repo_id: str = "local/vtb"):
    """The ``LeRobotDataset`` at ``root`` (videos decoded with PyAV)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    if not (root / "meta/info.json").exists():
        raise InputFileError(root, "not a LeRobot dataset (no meta/info.json)")
    return LeRobotDataset(repo_id, root=root, video_backend="pyav")
