"""A training run's folder: ``config.json`` (what was trained, and its status) and
``latest.json`` (which checkpoint is the newest); the checkpoints themselves are written by
the trainers (``adapter.checkpoint``)."""

from __future__ import annotations

import json
from pathlib import Path

from core.errors import InputFileError

CONFIG = "config.json"
LATEST = "latest.json"


def latest_checkpoint(run: Path) -> Path | None:
    """The newest checkpoint folder of ``run`` (None when it has none); it must be there."""
    path = run / LATEST
    if not path.exists():
        return None
    try:
        folder = run / "checkpoints" / str(json.loads(path.read_text())["checkpoint"])
    except (ValueError, KeyError, TypeError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None
    if not (folder / "model.safetensors").is_file():
        raise InputFileError(path, f"names checkpoint {folder.name}, which is missing")
    return folder


def checkpoint_step(run: Path) -> int:
    """Training steps behind the newest checkpoint of ``run`` (0 when it has none)."""
    path = run / LATEST
    if not path.exists():
        return 0
    try:
        return int(json.loads(path.read_text())["step"])
    except (ValueError, KeyError, TypeError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None


def load_run_config(run: Path) -> dict:
    try:
        config = json.loads((run / CONFIG).read_text())
    except (FileNotFoundError, NotADirectoryError):
        raise InputFileError(run, "not a training run (no config.json)") from None
    except (ValueError, OSError) as exc:
        raise InputFileError(run / CONFIG, f"unreadable ({exc})") from None
    if not isinstance(config, dict):
        raise InputFileError(run / CONFIG, "not a run configuration")
    return config
