"""``--resume`` means the same run: the settings stored with a run against the new ones.

Every resumable command (eval, record-policy, dagger, every ``train-*``) stores the settings
that shape its results beside them and, on ``--resume``, refuses any difference, naming the
setting (as its flag) and both values. Quietly taking the new value would merge two
different runs into one result; quietly keeping the old one would ignore what was asked.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path

from core.errors import ConfigError, InputFileError


def _canonical(value: object) -> object:
    """Tuples and lists, ints and equal floats, paths and strings compare as JSON does."""
    return json.loads(json.dumps(value, sort_keys=True, default=str))


def _show(value: object, width: int = 60) -> str:
    text = json.dumps(_canonical(value), sort_keys=True)
    return text if len(text) <= width else text[: width - 3] + "..."


def refuse_changed(
    where: str | Path,
    stored: Mapping[str, object],
    new: Mapping[str, object],
    *,
    flags: Mapping[str, str] | None = None,
    ignore: Iterable[str] = (),
) -> None:
    """A ConfigError for the first setting of ``new`` whose stored value differs (a setting
    the stored run did not record is not compared; ``ignore`` lists those that may change,
    such as a step count that may grow)."""
    skip = set(ignore)
    for key in sorted(new):
        if key in skip or key not in stored:
            continue
        if _canonical(stored[key]) != _canonical(new[key]):
            flag = (flags or {}).get(key, key)
            raise ConfigError(
                f"--resume: {where} was run with {flag} {_show(stored[key])}, not "
                f"{_show(new[key])}; resume with the same settings, or start a new run"
            )


def read_settings(path: Path) -> dict | None:
    """The settings stored at ``path`` (None when there are none)."""
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(path, f"unreadable run settings ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("settings"), dict):
        raise InputFileError(path, "not a run settings file (no settings object)")
    return data["settings"]


TRAIN_FLAGS = {
    "lr": "--lr",
    "seed": "--seed",
    "contact_weight": "--contact-weight",
    "chunks_per_batch": "--batch-size",
    "batch_size": "--batch-size",
    "with_force": "--with-force",
    "processes": "--processes",
}
"""The flag of each training setting the ``train-*`` commands take."""


def check_resumed_training(
    run: Path, stored: object, new: Mapping[str, object], given: Iterable[str] | None
) -> None:
    """Refuse to resume ``run`` (its stored training settings ``stored``) with other ones:
    those named in ``given`` (the flags a command line set), or all when None. The step count
    may grow and the device may change: neither shapes what is learned per step. The process
    count is compared only when given: a caller that resolved its own from the cores it has
    resumes the run on the run's (``core.run.data_parallel``)."""
    if not isinstance(stored, dict):
        raise InputFileError(run, "no stored training settings: cannot check --resume")
    names = set(new) if given is None else set(given)
    compared = {k: v for k, v in new.items() if k in names}
    ignore = ("steps", "device", *(("processes",) if given is None else ()))
    refuse_changed(run, stored, compared, flags=TRAIN_FLAGS, ignore=ignore)


def given_settings(args: object, fields: Mapping[str, str]) -> set[str]:
    """The settings (``fields``: argparse dest -> config field) whose flag was given: those
    flags default to None, so a resume compares what was asked, not the defaults."""
    return {field for dest, field in fields.items() if getattr(args, dest, None) is not None}


def given_or(value: object, default: object) -> object:
    return default if value is None else value
