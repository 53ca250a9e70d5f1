"""What an evaluation's ``--resume`` must share with the run it continues.

The settings are kept twice: in the ``.json.partial`` file (``unfinished.settings``) with the
trials done so far, and beside the trial recordings (``OUT/TASK_METHOD.eval_settings.json``),
so that a resume into the same ``--out`` with a new ``--json`` is the same run too.
``--trials`` may change (a resumed eval may run more), ``--workers`` and the executor only say
where trials run.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from core.errors import InputFileError
from core.run.atomic_file import write_json_atomic
from core.run.settings_check import refuse_changed
from study.evaluation.eval_result import UNFINISHED


def eval_settings(args: argparse.Namespace, backbone_id: str) -> dict:
    """The settings of ``vtb eval`` that shape its results, keyed by flag."""
    runs = {
        "--adapter": args.adapter,
        "--refiner": args.refiner,
        "--privileged-adapter": args.privileged_adapter,
    }
    return {
        "--task": args.task,
        "--backbone": backbone_id,
        **{flag: None if run is None else str(Path(run).resolve()) for flag, run in runs.items()},
        "--expert-at-contact": bool(args.expert_at_contact),
        "--method": args.method,
        "--seed": args.seed,
        "--latency": args.latency,
        "--prefetch": args.prefetch,
        "--limit": args.limit,
        "--force-update": args.force_update,
        "--out": str(Path(args.out).resolve()),
    }


def check_eval_resume(partial: Path, settings: dict) -> None:
    """Refuse to resume the eval kept in ``partial`` with other settings."""
    try:
        entries = json.loads(partial.read_text())
        stored = entries[0][UNFINISHED].get("settings", {})
    except (OSError, ValueError, KeyError, IndexError, TypeError, AttributeError) as exc:
        raise InputFileError(partial, f"not an interrupted eval's results ({exc})") from None
    if not isinstance(stored, dict):
        raise InputFileError(partial, "unreadable settings (not an object)")
    refuse_changed(partial, stored, settings)


SETTINGS_SUFFIX = ".eval_settings.json"


def trial_settings_path(out: Path, task: str, method: str) -> Path:
    """Where the settings of ``method``'s trials on ``task`` in ``out`` are kept."""
    return out / f"{task}_{method}{SETTINGS_SUFFIX}"


def keep_trial_settings(out: Path, task: str, method: str, settings: dict, resume: bool) -> None:
    """With ``resume``, refuse trials in ``out`` recorded with other settings; then keep these
    beside them. (Trials from before the settings were kept there are checked by the
    ``.json.partial`` alone.)"""
    path = trial_settings_path(out, task, method)
    if resume and path.exists():
        try:
            stored = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise InputFileError(path, f"unreadable eval settings ({exc})") from None
        if not isinstance(stored, dict):
            raise InputFileError(path, "unreadable eval settings (not an object)")
        refuse_changed(f"{out} (its {task} {method} trials)", stored, settings)
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(path, settings)
