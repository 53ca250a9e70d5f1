"""``--resume``: the run must belong to the residual set it is resumed on; from which step.

A run's ``config.json`` keeps the manifest of the set it was trained on. Resuming on another
set (another backbone, target, space, source or size), or with other dimensions, is refused
rather than silently mixing two data sets in one model.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from core.errors import ConfigError, InputFileError
from core.run.run_folder import checkpoint_step, latest_checkpoint

IDENTITY = (
    "backbone",
    "target",
    "space",
    "source",
    "tasks",
    "counts",
    "action_names",
    "force_names",
    "config",
)
"""Manifest entries that identify a residual set."""


def _short(value: object, width: int = 70) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= width else text[: width - 3] + "..."


def check_same_residuals(
    run: Path, saved: dict, manifest: dict, residuals: Path, dims: dict, model_dims: dict
) -> None:
    """Refuse to resume ``run`` (its ``config.json`` is ``saved``) on another residual set."""
    old = saved.get("manifest")
    if not isinstance(old, dict):
        raise InputFileError(run / "config.json", "no residual manifest: cannot check --resume")
    for key in IDENTITY:
        if old.get(key) != manifest.get(key):
            raise ConfigError(
                f"--resume: {run} was trained on another residual set ({key} "
                f"{_short(old.get(key))}; {residuals} has {_short(manifest.get(key))})"
            )
    for key, value in dims.items():
        if model_dims.get(key) != value:
            raise ConfigError(
                f"--resume: {run} has {key} {model_dims.get(key)}, {residuals} needs {value}"
            )


def resume_point(run: Path, steps: int, log: Callable[[str], None]) -> tuple[int, dict]:
    """(step to resume from, the newest checkpoint's metrics); says which, through ``log``."""
    start = checkpoint_step(run)
    if steps < start:
        raise ConfigError(f"--steps {steps}: {run} already has {start} steps (ask for more)")
    folder = latest_checkpoint(run)
    metrics: dict = {}
    if folder is not None:
        try:
            metrics = json.loads((folder / "state.json").read_text())
        except (OSError, ValueError) as exc:
            raise InputFileError(folder / "state.json", f"unreadable ({exc})") from None
    if folder is None:
        log(f"{run}: no checkpoint yet; training from step 0 of {steps}")
    elif start >= steps:
        log(f"{run}: already trained {start} of {steps} steps; nothing to do")
    else:
        log(f"{run}: resuming from step {start} of {steps} ({folder.name})")
    return start, metrics
