"""The recipes' table: recipe x method x task, with paired tests and operator cost.

Each cell is strict success k/n with its Wilson 95% interval, loose success, and the exact
McNemar test on the seeds it shares with the same method at the baseline recipe (50 plain
demonstrations), at the step before in its own family (``dagger-operator-r1`` before ``-r2``,
``demos-100`` before ``demos-200``) and, for a residual method, with its recipe's backbone.
With two plain demonstration counts or more, a scaling table lists each method's strict
success by count. The cost table gives each recipe's operator time per task
and its strict success per operator-hour.
"""

from __future__ import annotations

import re

from study.analysis.stats import mcnemar_exact, wilson_interval
from study.analysis.task_columns import task_columns

BASELINE_RECIPE = "demos-50"
"""What every recipe is paired against: the study's 50 plain demonstrations."""
TASK_ORDER = ("pump_bottle", "insert_plug", "flip_rocker_switch", "clean_whiteboard")
PLAIN = "demos"
"""The family of the plain recipes, ``demos-N``: the scaling table's rows."""
_NUMBERED = re.compile(r"(?P<family>.+)-r?(?P<count>\d+)")


def family_and_count(recipe: str) -> tuple[str, int]:
    """``demos-100`` -> (demos, 100); ``dagger-operator-r2`` -> (dagger-operator, 2)."""
    m = _NUMBERED.fullmatch(recipe)
    return (m["family"], int(m["count"])) if m else (recipe, 0)


def recipe_order(recipe: str, baseline: str = BASELINE_RECIPE) -> tuple:
    """The baseline first, then the plain recipes by demonstration count, then each other
    family by its count or round (not ``demos-100`` before ``demos-25``)."""
    family, count = family_and_count(recipe)
    return (recipe != baseline, family != PLAIN, family, count)


def previous_in_family(
    recipe: str, recipes: list[str], baseline: str = BASELINE_RECIPE
) -> str | None:
    """The recipe of the same family at the nearest lower count or round among ``recipes``;
    None when there is none, or when it is the baseline (every cell is paired with that)."""
    family, count = family_and_count(recipe)
    lower = [r for r in recipes if (f := family_and_count(r))[0] == family and f[1] < count]
    if not lower or recipe == baseline:
        return None
    previous = max(lower, key=lambda r: family_and_count(r)[1])
    return None if previous == baseline else previous


def _rate(k: int, n: int) -> str:
    ci = wilson_interval(k, n)
    return f"{k}/{n} ({100 * ci.low:.0f}-{100 * ci.high:.0f})"


def _paired(entry: dict, base: dict | None) -> str:
    if base is None or entry is base:
        return ""
    mine = {o["seed"]: bool(o["strict"]) for o in entry.get("outcomes", [])}
    theirs = {o["seed"]: bool(o["strict"]) for o in base.get("outcomes", [])}
    shared = sorted(set(mine) & set(theirs))
    if not shared:
        return ", no shared seeds"
    only_mine = sum(mine[s] and not theirs[s] for s in shared)
    only_base = sum(theirs[s] and not mine[s] for s in shared)
    p = mcnemar_exact(only_mine, only_base)
    return f", {only_mine}/{only_base}, p={p:.2g}"


def render_recipes(entries: list[dict], baseline: str = BASELINE_RECIPE) -> str:
    """Markdown tables of the entries that name a ``recipe``."""
    rows = [e for e in entries if e.get("recipe")]
    tasks = task_columns((e["task"] for e in rows), TASK_ORDER)
    recipes = sorted({e["recipe"] for e in rows}, key=lambda r: recipe_order(r, baseline))
    methods = sorted({e["method"] for e in rows})
    by = {(e["recipe"], e["method"], e["task"]): e for e in rows}
    head = "| recipe | method | " + " | ".join(tasks) + " |"
    out = [
        "### Strict success by recipe",
        "",
        "k/n (Wilson 95%, %), loose k/n; then the seeds only this cell won / only the same "
        f"method at `{baseline}` won, and the exact McNemar p; the same against the step "
        "before in the recipe's family (`vs demos-100`, `vs dagger-operator-r1`) and, for a "
        "residual method, against the recipe's own backbone.",
        "",
        head,
        "|" + " --- |" * (len(tasks) + 2),
    ]
    for recipe in recipes:
        previous = previous_in_family(recipe, recipes, baseline)
        for method in methods:
            cells = []
            for task in tasks:
                e = by.get((recipe, method, task))
                if e is None:
                    cells.append("-")
                    continue
                base = by.get((baseline, method, task))
                cell = f"{_rate(e['n_strict'], e['trials'])}, loose {e['n_loose']}/{e['trials']}"
                cell += _paired(e, base)
                before = by.get((previous, method, task))
                if before is not None:
                    cell += f"; vs {previous}" + _paired(e, before).removeprefix(",")
                backbone = by.get((recipe, "backbone", task))
                if method != "backbone" and backbone is not None:
                    cell += "; vs its backbone" + _paired(e, backbone).removeprefix(",")
                cells.append(cell)
            if any(c != "-" for c in cells):
                out.append(f"| {recipe} | {method} | " + " | ".join(cells) + " |")
    out += _scaling(by, tasks, methods)
    out += [
        "",
        "### Operator cost by recipe",
        "",
        "Seconds of the operator's time behind each recipe's training data, the "
        "demonstrations thrown away (no strict success), and the best strict success rate "
        "of any method per operator-hour.",
        "",
        "| recipe | task | demo s | labelling s | intervention s | thrown away | operator h "
        "| best strict % | % per operator-h |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for recipe in recipes:
        for task in tasks:
            cells = [e for (r, _, t), e in by.items() if r == recipe and t == task]
            costed = [e for e in cells if "cost" in e]
            if not costed:
                continue
            cost = costed[0]["cost"]
            seconds = cost["demo_seconds"] + cost["labelling_seconds"]
            seconds += cost["intervention_seconds"]
            hours = seconds / 3600.0
            best = max(100 * e["n_strict"] / e["trials"] for e in cells if e["trials"])
            per_hour = best / hours if hours else float("nan")
            out.append(
                f"| {recipe} | {task} | {cost['demo_seconds']:.0f} "
                f"| {cost['labelling_seconds']:.0f} | {cost['intervention_seconds']:.0f} "
                f"| {cost['thrown_away']} | {hours:.2f} | {best:.0f} | {per_hour:.0f} |"
            )
    return "\n".join(out) + "\n"


def _scaling(by: dict, tasks: list[str], methods: list[str]) -> list[str]:
    """The demonstration-scaling table (plain recipes only), when two counts or more are in."""
    counts = sorted({c for (r, _, _) in by for f, c in [family_and_count(r)] if f == PLAIN})
    if len(counts) < 2:
        return []
    out = [
        "",
        "### Strict success by number of plain demonstrations",
        "",
        "k/n (Wilson 95%, %); the paired tests are in the table above.",
        "",
        "| task | method | " + " | ".join(str(c) for c in counts) + " |",
        "|" + " --- |" * (len(counts) + 2),
    ]
    for task in tasks:
        for method in methods:
            cells = [by.get((f"{PLAIN}-{c}", method, task)) for c in counts]
            if sum(e is not None for e in cells) >= 2:  # one count is no curve
                shown = ["-" if e is None else _rate(e["n_strict"], e["trials"]) for e in cells]
                out.append(f"| {task} | {method} | " + " | ".join(shown) + " |")
    return out
