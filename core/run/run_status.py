"""Whether a training run trained every step it was asked for.

``RUN/config.json`` carries ``status``: ``{"steps_done", "steps_planned", "finished"}``,
rewritten (atomically) at every checkpoint. The steps done are read from ``latest.json``, the
newest checkpoint, so a crash between the two files cannot overstate them; runs written before
the status existed are judged from their ``train.steps``. Evaluation refuses an unfinished run
unless told otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from core.errors import ConfigError, InputFileError
from core.run.atomic_file import write_json_atomic
from core.run.run_folder import CONFIG, checkpoint_step, load_run_config

STATUS = "status"


@dataclass(frozen=True)
class RunStatus:
    steps_done: int
    """Optimiser steps in the newest checkpoint (0: none yet)."""
    steps_planned: int
    """Steps the run was asked for (the last ``--steps``)."""

    @property
    def finished(self) -> bool:
        return self.steps_done >= self.steps_planned

    def to_dict(self) -> dict:
        return {
            "steps_done": self.steps_done,
            "steps_planned": self.steps_planned,
            "finished": self.finished,
        }


def run_status(run: str | Path) -> RunStatus:
    """Steps done (from the newest checkpoint) against steps planned (from the config)."""
    run = Path(run)
    config = load_run_config(run)
    try:
        planned = int((config.get(STATUS) or {}).get("steps_planned", config["train"]["steps"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(run / CONFIG, f"no planned step count ({exc})") from None
    return RunStatus(checkpoint_step(run), planned)


def write_status(run: Path, steps_done: int, steps_planned: int) -> RunStatus:
    """Record the progress in ``config.json`` (and the plan in ``train.steps``)."""
    config = load_run_config(run)
    status = RunStatus(steps_done, steps_planned)
    config[STATUS] = status.to_dict()
    if isinstance(config.get("train"), dict):
        config["train"]["steps"] = steps_planned
    write_json_atomic(run / CONFIG, config)
    return status


def refuse_unfinished(
    run: str | Path, what: str, allow: bool = False, allow_flag: bool = True
) -> RunStatus:
    """The run's status; a ConfigError for an unfinished run unless ``allow``. ``allow_flag``:
    the command has ``--allow-unfinished``, so the refusal may offer it."""
    status = run_status(run)
    if not status.finished and not allow:
        offer = ", or pass --allow-unfinished" if allow_flag else ""
        raise ConfigError(
            f"{what} {run}: unfinished ({status.steps_done} of {status.steps_planned} steps); "
            f"continue its training with --resume --out {run} in the command that trained it"
            f"{offer}"
        )
    return status
