"""The one typed reader of evaluation results (``vtb eval --json``), for ``report`` and
``diagnose``: every entry is checked whole, field by field, before any table is made.

A refusal names the file, the entry (``#i``, from 1) and the field, and says what was
expected, because JSON edited by hand or merged by scripts is where wrong types come from: a
``"no"`` that Python would count as a win, a count above the trials run. One trial is counted
once: a file given twice, or two entries naming the same trial recording, are refused.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from core.errors import InputFileError
from study.analysis.entry_checks import check_rates, check_recipe_agreement, check_trial_files
from study.evaluation.eval_result import UNFINISHED
from study.training.backbones.registry import BACKBONE_POLICIES, DEFAULT_POLICY
from teleop.tasks.registry import TASKS

REQUIRED = ("task", "method", "trials", "n_strict", "n_loose")

BACKBONE_FIELDS = ("parameters", "train_seconds")
"""What an entry may say of its backbone (an optional ``backbone`` object; null: not recorded)."""

COST_FIELDS = (
    "demo_seconds",
    "labelling_seconds",
    "intervention_seconds",
    "episodes",
    "thrown_away",
    "operator_seconds",
)
"""What a recipe's data cost (an optional ``cost`` object of an entry)."""


@dataclass(frozen=True)
class TrialRecord:
    """One trial of an entry: its seed, outcome and recording."""

    seed: int
    strict: bool
    loose: bool
    duration: float | None = None
    file: str | None = None
    """As written: absolute, or relative to the JSON file's folder."""
    chunk_seconds: float | None = None
    """Mean wall s of one backbone chunk in the trial (None: not recorded)."""
    added_seconds: float | None = None
    """Mean wall s per chunk the method added to the backbone's (None: not recorded)."""


@dataclass(frozen=True)
class ResultEntry:
    """One (method, task) entry, checked: counts agree with each other and with outcomes."""

    source: Path
    task: str
    method: str
    trials: int
    n_strict: int
    n_loose: int
    outcomes: tuple[TrialRecord, ...] = ()
    recipe: str | None = None
    cost: Mapping[str, float] | None = None
    policy: str = DEFAULT_POLICY
    """The backbone's lerobot policy type (entries written before it was recorded: ACT's)."""
    backbone: Mapping[str, float | None] = field(default_factory=lambda: MappingProxyType({}))
    """Its parameter count and training seconds, where the entry records them."""
    raw: Mapping[str, object] = field(default_factory=lambda: MappingProxyType({}))
    """The entry as read (other fields kept for the tables that want them)."""

    def trial_path(self, trial: TrialRecord) -> Path | None:
        """The trial's recording: a relative ``file`` is taken from the JSON's folder."""
        if trial.file is None:
            return None
        path = Path(trial.file)
        return path if path.is_absolute() else self.source.parent / path

    def as_dict(self) -> dict:
        """The entry as the tables read it (the raw entry, counts as checked)."""
        return {
            **self.raw,
            "task": self.task,
            "method": self.method,
            "trials": self.trials,
            "n_strict": self.n_strict,
            "n_loose": self.n_loose,
            "policy": self.policy,
            "backbone": dict(self.backbone),
            "outcomes": [o.__dict__.copy() for o in self.outcomes],
        }


class _Where:
    """Names the place of a bad field: ``FILE: entry #i (method/task): field``."""

    def __init__(self, path: Path, index: int, item: Mapping) -> None:
        self.path, self.index, self.item = path, index, item

    def fail(self, name: str, problem: str) -> InputFileError:
        label = f"entry #{self.index}"
        method, task = self.item.get("method"), self.item.get("task")
        if isinstance(method, str) and isinstance(task, str):
            label += f" ({method}/{task})"
        return InputFileError(self.path, f"{label}: {name} {problem}")


def _int(where: _Where, item: Mapping, name: str, low: int) -> int:
    value = item.get(name)
    if isinstance(value, bool) or not isinstance(value, int):
        raise where.fail(name, f"must be a whole number, got {json.dumps(value)}")
    if value < low:
        raise where.fail(name, f"must be {low} or more, got {value}")
    return value


def _bool(where: _Where, item: Mapping, name: str) -> bool:
    value = item.get(name)
    if not isinstance(value, bool):
        raise where.fail(name, f"must be true or false, got {json.dumps(value)}")
    return value


def _str(where: _Where, item: Mapping, name: str) -> str:
    value = item.get(name)
    if not isinstance(value, str) or not value:
        raise where.fail(name, f"must be a non-empty string, got {json.dumps(value)}")
    return value


def _number(where: _Where, value: object, name: str) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value < 0:
        raise where.fail(name, f"must be a number, 0 or more, got {json.dumps(value)}")
    return float(value)


def _outcome(where: _Where, i: int, o: object) -> TrialRecord:
    name = f"outcomes[{i}]"
    if not isinstance(o, dict):
        raise where.fail(name, f"must be an object with seed, strict, loose, got {json.dumps(o)}")
    missing = [k for k in ("seed", "strict", "loose") if k not in o]
    if missing:
        raise where.fail(name, f"needs seed, strict, loose; {', '.join(missing)} missing")
    sub = _Where(where.path, where.index, where.item)
    try:
        seed = _int(sub, o, "seed", 0)
        strict, loose = _bool(sub, o, "strict"), _bool(sub, o, "loose")
    except InputFileError as exc:  # name the outcome, not just its field
        raise InputFileError(where.path, exc.problem.replace(": ", f": {name}.", 1)) from None
    duration = o.get("duration")
    if duration is not None:
        duration = _number(where, duration, f"{name}.duration")
    file = o.get("file")
    if file is not None and (not isinstance(file, str) or not file):
        raise where.fail(f"{name}.file", f"must be a path, got {json.dumps(file)}")
    chunk, added = (
        None if o.get(k) is None else _number(where, o[k], f"{name}.{k}")
        for k in ("chunk_seconds", "added_seconds")
    )
    return TrialRecord(seed, strict, loose, duration, file, chunk, added)


def _cost(where: _Where, value: object) -> Mapping[str, float]:
    if not isinstance(value, dict):
        raise where.fail("cost", f"must be an object of numbers, got {json.dumps(value)}")
    unknown = sorted(set(value) - set(COST_FIELDS))
    if unknown:
        raise where.fail(
            "cost", f"has unknown {', '.join(unknown)}; known: {', '.join(COST_FIELDS)}"
        )
    return MappingProxyType({k: _number(where, v, f"cost.{k}") for k, v in value.items()})


def _backbone(where: _Where, value: object) -> Mapping[str, float | None]:
    if not isinstance(value, dict):
        raise where.fail("backbone", f"must be an object, got {json.dumps(value)}")
    unknown = sorted(set(value) - set(BACKBONE_FIELDS))
    if unknown:
        raise where.fail(
            "backbone", f"has unknown {', '.join(unknown)}; known: {', '.join(BACKBONE_FIELDS)}"
        )
    return MappingProxyType(
        {k: None if v is None else _number(where, v, f"backbone.{k}") for k, v in value.items()}
    )


def parse_entry(path: Path, index: int, item: object) -> ResultEntry:
    """One entry of ``path`` (``index`` from 1), checked whole."""
    if not isinstance(item, dict):
        raise InputFileError(path, f"entry #{index}: must be an object, got {json.dumps(item)}")
    where = _Where(path, index, item)
    if UNFINISHED in item:
        planned = item[UNFINISHED]
        planned = planned.get("trials_planned", "?") if isinstance(planned, dict) else "?"
        raise where.fail(
            UNFINISHED,
            f"is set: an unfinished eval ({item.get('trials')} of {planned} trials); "
            "finish it with vtb eval --resume",
        )
    missing = [k for k in REQUIRED if k not in item]
    if missing:
        raise where.fail(", ".join(missing), f"missing: entries need {', '.join(REQUIRED)}")
    task, method = _str(where, item, "task"), _str(where, item, "method")
    if task not in TASKS:
        raise where.fail("task", f"{task!r} is unknown; known: {', '.join(TASKS.names())}")
    trials = _int(where, item, "trials", 1)
    n_strict, n_loose = _int(where, item, "n_strict", 0), _int(where, item, "n_loose", 0)
    for name, n in (("n_strict", n_strict), ("n_loose", n_loose)):
        if n > trials:
            raise where.fail(name, f"is {n}, above trials ({trials})")
    outcomes: tuple[TrialRecord, ...] = ()
    if "outcomes" in item:
        raw = item["outcomes"]
        if not isinstance(raw, list):
            raise where.fail("outcomes", f"must be a list, got {json.dumps(raw)}")
        outcomes = tuple(_outcome(where, i, o) for i, o in enumerate(raw))
        seeds = [o.seed for o in outcomes]
        if len(set(seeds)) != len(seeds):
            raise where.fail("outcomes", "have a seed given twice")
        counted = {
            "trials": (trials, len(outcomes)),
            "n_strict": (n_strict, sum(o.strict for o in outcomes)),
            "n_loose": (n_loose, sum(o.loose for o in outcomes)),
        }
        for name, (given, listed) in counted.items():
            if given != listed:
                raise where.fail(name, f"is {given}, but the outcomes listed give {listed}")
    check_rates(where.fail, item, (trials, n_strict, n_loose))
    check_trial_files(where.fail, task, outcomes)
    recipe = item.get("recipe")
    if recipe is not None and (not isinstance(recipe, str) or not recipe):
        raise where.fail("recipe", f"must be a non-empty string, got {json.dumps(recipe)}")
    cost = _cost(where, item["cost"]) if item.get("cost") is not None else None
    policy = item.get("policy", DEFAULT_POLICY)
    if not isinstance(policy, str) or policy not in BACKBONE_POLICIES:
        known = ", ".join(BACKBONE_POLICIES.names())
        raise where.fail("policy", f"{json.dumps(policy)} is unknown; known: {known}")
    backbone = _backbone(where, item["backbone"]) if "backbone" in item else MappingProxyType({})
    return ResultEntry(
        path, task, method, trials, n_strict, n_loose, outcomes, recipe, cost, policy, backbone,
        MappingProxyType(dict(item)),
    )  # fmt: skip


def _read(path: Path) -> list:
    try:
        data = json.loads(path.read_text())
    except (FileNotFoundError, NotADirectoryError):
        raise InputFileError(path, "no such file") from None
    except IsADirectoryError:
        raise InputFileError(path, "a folder, not an evaluation JSON file") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputFileError(path, f"not evaluation JSON ({exc})") from None
    items = data if isinstance(data, list) else [data]
    if not items:
        raise InputFileError(path, "holds no entries (an empty list)")
    return items


def load_result_entries(paths: list[str | Path]) -> list[ResultEntry]:
    """Entries of every file, in order. Refused, naming the file: a file given twice, a
    (recipe, method, task) given twice, a trial recording that two entries list, entries of one
    recipe and task that disagree (:mod:`study.analysis.entry_checks`)."""
    entries: list[ResultEntry] = []
    seen_files: dict[Path, Path] = {}
    origin: dict[tuple[str, str, str], Path] = {}
    trial_owner: dict[Path, tuple[Path, str]] = {}
    for p in map(Path, paths):
        key_file = p.resolve()
        if key_file in seen_files:
            raise InputFileError(
                p, f"given twice (also as {seen_files[key_file]}): one trial counts once"
            )
        seen_files[key_file] = p
        for index, item in enumerate(_read(p), start=1):
            entry = parse_entry(p, index, item)
            key = (entry.recipe or "", entry.method, entry.task, entry.policy)
            if key in origin:
                recipe = f" of recipe {key[0]}" if key[0] else ""
                policy = "" if entry.policy == DEFAULT_POLICY else f" ({entry.policy} backbone)"
                raise InputFileError(
                    p,
                    f"entry {key[1]}/{key[2]}{recipe}{policy} given twice (also in {origin[key]})",
                )
            origin[key] = p
            for trial in entry.outcomes:
                path = entry.trial_path(trial)
                if path is None:
                    continue
                label = f"{entry.method}/{entry.task} seed {trial.seed}"
                owner = trial_owner.setdefault(path.resolve(), (p, label))
                if owner != (p, label):
                    raise InputFileError(
                        p, f"{label}: trial {path} is also {owner[1]} in {owner[0]}"
                    )
            entries.append(entry)
    check_recipe_agreement(entries)
    return entries
