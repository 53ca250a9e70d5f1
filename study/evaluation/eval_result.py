"""Results of closed-loop evaluation: per-trial outcomes, their counts, the JSON file.

``vtb eval --json X.json`` keeps the trials done so far in ``X.json.partial`` (replaced
atomically after every trial, each entry marked ``unfinished``); the finished file is written
whole at the end and the partial one removed, so a crash or a kill keeps what ran and never
leaves a file that looks complete. Each trial's recording is stored relative to the JSON
file's folder (:func:`trial_path` reads it back), so the file means the same on any machine.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from core.errors import InputFileError, OutputExistsError
from core.partial import partial_path
from core.run.atomic_file import write_json_atomic

UNFINISHED = "unfinished"
"""Key of a partial file's entries: ``{"trials_planned": N}``."""


@dataclass(frozen=True)
class TrialOutcome:
    seed: int
    strict: bool
    loose: bool
    duration: float
    file: str
    # Measurements, not the outcome: a trial read back on resume is the same trial without them.
    chunk_seconds: float | None = field(default=None, compare=False)
    """Mean wall seconds of one backbone chunk in this trial (one torch thread); None when
    not measured (a trial read back from its recording on resume, a policy without chunks)."""
    added_seconds: float | None = field(default=None, compare=False)
    """Mean wall seconds per chunk the method adds to the backbone's (the adapter's encoding
    and residuals, the refiner's refinement); about 0 for the backbone alone."""


@dataclass
class EvalResult:
    task: str
    method: str
    trials: int = 0
    n_strict: int = 0
    n_loose: int = 0
    outcomes: list[TrialOutcome] = field(default_factory=list)

    @property
    def sr_strict(self) -> float:
        return self.n_strict / self.trials if self.trials else 0.0

    @property
    def sr_loose(self) -> float:
        return self.n_loose / self.trials if self.trials else 0.0

    @property
    def rho_sl(self) -> float | None:
        """N_strict / N_loose, None when nothing reached the loose criterion."""
        return self.n_strict / self.n_loose if self.n_loose else None

    def to_dict(self, folder: Path | None = None) -> dict:
        """The JSON entry; with ``folder`` (the JSON file's), trial files relative to it."""
        outcomes = [asdict(o) for o in self.outcomes]
        if folder is not None:
            for o in outcomes:
                o["file"] = os.path.relpath(o["file"], folder) if o["file"] else o["file"]
        return {
            "task": self.task,
            "method": self.method,
            "trials": self.trials,
            "n_strict": self.n_strict,
            "n_loose": self.n_loose,
            "sr_strict": self.sr_strict,
            "sr_loose": self.sr_loose,
            "rho_sl": self.rho_sl,
            "outcomes": outcomes,
        }


def result_of(task: str, method: str, outcomes: list[TrialOutcome]) -> EvalResult:
    """The result of ``outcomes`` (any order), in seed order."""
    result = EvalResult(task, method)
    for outcome in sorted(outcomes, key=lambda o: o.seed):
        result.outcomes.append(outcome)
        result.trials += 1
        result.n_strict += outcome.strict
        result.n_loose += outcome.loose
    return result


def read_result(path: Path) -> EvalResult:
    """The first entry of an eval JSON (or its ``.json.partial``), trial files resolved from
    the file's folder."""
    try:
        data = json.loads(path.read_text())[0]
        result = EvalResult(
            data["task"], data["method"], data["trials"], data["n_strict"], data["n_loose"]
        )
        result.outcomes = [
            TrialOutcome(**{**o, "file": str(trial_path(path, o["file"]))})
            for o in data.get("outcomes", [])
        ]
    except (OSError, ValueError, KeyError, IndexError, TypeError, AttributeError) as exc:
        raise InputFileError(path, f"not an eval's results ({type(exc).__name__}: {exc})") from None
    return result


def with_timings_of(result: EvalResult, earlier: EvalResult) -> EvalResult:
    """``result`` with each trial's chunk timings taken from ``earlier``'s same seed where
    ``result`` read the trial back from its recording (which keeps no timings)."""
    measured = {o.seed: o for o in earlier.outcomes if o.chunk_seconds is not None}
    outcomes = [
        replace(o, chunk_seconds=m.chunk_seconds, added_seconds=m.added_seconds)
        if o.chunk_seconds is None and (m := measured.get(o.seed)) is not None and m == o
        else o
        for o in result.outcomes
    ]
    return replace(result, outcomes=outcomes)


def write_results(results: list[EvalResult], path: Path) -> None:
    """One JSON entry per (task, method), written whole (a temporary file, then a rename)."""
    if path.exists():
        raise OutputExistsError(path)
    write_json_atomic(path, [r.to_dict(path.parent) for r in results])


def write_partial_results(
    result: EvalResult, path: Path, planned: int, settings: dict | None = None
) -> Path:
    """The trials done so far, beside the final ``path``, marked unfinished; with the
    ``settings`` that a ``--resume`` must share (``study.evaluation.resume_settings``)."""
    unfinished = {"trials_planned": planned, **({"settings": settings} if settings else {})}
    entry = {**result.to_dict(path.parent), UNFINISHED: unfinished}
    return write_json_atomic(partial_path(path), [entry])


def trial_path(json_path: Path, file: str) -> Path:
    """A trial's recording as stored in ``json_path`` (relative to its folder; an absolute path,
    as older files hold, stays itself)."""
    return Path(json_path).parent / file
