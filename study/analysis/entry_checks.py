"""What an entry of evaluation results must agree with beyond its own types: the rates it
states with its counts, its trial files with its task, and the other entries of its recipe and
task with its cost and its seeds. Each refusal names the file, the entry and the field."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from core.errors import InputFileError
from teleop.tasks.registry import TASKS

if TYPE_CHECKING:
    from study.analysis.result_loader import ResultEntry, TrialRecord

RATES: dict[str, Callable[[int, int, int], float | None]] = {
    "sr_strict": lambda trials, strict, loose: strict / trials,
    "sr_loose": lambda trials, strict, loose: loose / trials,
    "rho_sl": lambda trials, strict, loose: strict / loose if loose else None,
}
"""The rates an entry may state, from (trials, n_strict, n_loose)."""
RATE_TOLERANCE = 1e-9


def check_rates(
    fail: Callable[[str, str], InputFileError], item: Mapping, counts: tuple[int, int, int]
) -> None:
    """Each stated rate is what the counts give (``fail(field, problem)`` makes the error)."""
    for name, rate in RATES.items():
        if name not in item:
            continue
        stated, expected = item[name], rate(*counts)
        if expected is None:
            if stated is not None:
                raise fail(name, f"is {json.dumps(stated)}, but n_loose is 0 (expected null)")
            continue
        number = isinstance(stated, int | float) and not isinstance(stated, bool)
        if not number or not math.isclose(stated, expected, abs_tol=RATE_TOLERANCE):
            raise fail(
                name,
                f"is {json.dumps(stated)}, but the counts (trials {counts[0]}, n_strict "
                f"{counts[1]}, n_loose {counts[2]}) give {expected:.6g}",
            )


def file_task(name: str) -> str | None:
    """The task a trial recording's file name (``TASK_SEED_METHOD.mcap``) says, if any."""
    known = [t for t in TASKS.names() if name.startswith(f"{t}_")]
    return max(known, key=len) if known else None


def check_trial_files(
    fail: Callable[[str, str], InputFileError], task: str, outcomes: Sequence[TrialRecord]
) -> None:
    """Every trial file named for a task is named for the entry's task."""
    for i, o in enumerate(outcomes):
        if o.file is None:
            continue
        named = file_task(Path(o.file).name)
        if named is not None and named != task:
            raise fail(
                f"outcomes[{i}].file",
                f"{o.file} is a trial of {named}, not of the entry's task {task}",
            )


def check_recipe_agreement(entries: Sequence[ResultEntry]) -> None:
    """Entries of one recipe, backbone policy and task (its methods) share the recipe's one
    cost, and list the same trial seeds, so the paired tests and the cost table read one run."""
    first: dict[tuple[str, str, str], ResultEntry] = {}
    for e in entries:
        if e.recipe is None:
            continue
        other = first.setdefault((e.recipe, e.policy, e.task), e)
        if other is e:
            continue
        label = f"entry {e.method}/{e.task} of recipe {e.recipe} ({e.policy} backbone)"
        there = f"{other.method}'s in {other.source}"
        if e.cost is not None and other.cost is not None and dict(e.cost) != dict(other.cost):
            differ = sorted(k for k in {*e.cost, *other.cost} if e.cost.get(k) != other.cost.get(k))
            raise InputFileError(
                e.source,
                f"{label}: cost differs from {there} ({', '.join(differ)}): one recipe's data "
                "has one cost; were two runs mixed?",
            )
        seeds, others = {o.seed for o in e.outcomes}, {o.seed for o in other.outcomes}
        if seeds and others and seeds != others:
            raise InputFileError(
                e.source,
                f"{label}: outcomes are seeds {_span(seeds)}, {there} are {_span(others)}: "
                "one recipe's methods are tried on the same seeds; were two runs mixed?",
            )


def require_costs(entries: Sequence[ResultEntry]) -> None:
    """The cost table needs every recipe entry's cost."""
    for e in entries:
        if e.recipe is not None and e.cost is None:
            raise InputFileError(
                e.source,
                f"entry {e.method}/{e.task} of recipe {e.recipe}: cost missing, and the "
                "recipes' table shows each recipe's operator cost (vtb recipe writes it)",
            )


def _span(seeds: set[int]) -> str:
    return f"{min(seeds)}..{max(seeds)} ({len(seeds)})"
