"""The backbones' table (``vtb report --backbones``): backbone x method rows, task columns.

One table per recipe (its pool of demonstrations). Each cell is strict success k/n with its
Wilson 95% interval and, for a method on top of a backbone, the exact McNemar test against
that same backbone (the same policy type, recipe and task) on the seeds both ran. A cost table
gives each backbone's parameter count, training time, inference time per chunk and the time
each method adds per chunk, from what the entries record ("n/a" where they do not: entries
written before these were recorded).
"""

from __future__ import annotations

from collections.abc import Iterable

from study.analysis.recipe_table import TASK_ORDER, recipe_order
from study.analysis.stats import mcnemar_exact, wilson_interval
from study.analysis.task_columns import task_columns
from study.methods.names import MethodName
from study.training.backbones.registry import BACKBONE_POLICIES, DEFAULT_POLICY

METHOD_ORDER = (MethodName.BACKBONE, MethodName.REFINER, MethodName.VT_BRIDGE)
"""The paper's rows per backbone: the backbone alone, the VLA-Touch refiner, VT-Bridge."""
NOT_RECORDED = "n/a"


def policy_of(entry: dict) -> str:
    """An entry's backbone policy type (ACT's for entries written before it was recorded)."""
    return entry.get("policy") or DEFAULT_POLICY


def policy_order(policies: Iterable[str]) -> list[str]:
    """The registered policies in the registry's order, then any other name sorted."""
    found = set(policies)
    known = BACKBONE_POLICIES.names()
    return [p for p in known if p in found] + sorted(found - set(known))


def method_order(methods: Iterable[str]) -> list[str]:
    """The paper's three methods first, in its order, then any other sorted."""
    found = set(methods)
    return [m for m in METHOD_ORDER if m in found] + sorted(found - set(METHOD_ORDER))


def strict_by_seed(entry: dict) -> dict[int, bool]:
    return {o["seed"]: bool(o["strict"]) for o in entry.get("outcomes", [])}


def discordant(mine: dict, theirs: dict) -> tuple[int, int, int]:
    """(shared keys, keys only ``mine`` won, keys only ``theirs`` won) of two outcome maps."""
    shared = mine.keys() & theirs.keys()
    return (
        len(shared),
        sum(mine[s] and not theirs[s] for s in shared),
        sum(theirs[s] and not mine[s] for s in shared),
    )


def rate(k: int, n: int) -> str:
    """``15/20 (53-89)``: the count and its Wilson 95% interval in %."""
    ci = wilson_interval(k, n)
    return f"{k}/{n} ({100 * ci.low:.0f}-{100 * ci.high:.0f})"


def _cell(entry: dict, backbone: dict | None) -> str:
    text = rate(entry["n_strict"], entry["trials"])
    if backbone is None or entry is backbone:
        return text
    shared, won, lost = discordant(strict_by_seed(entry), strict_by_seed(backbone))
    if not shared:
        return text + "; no seeds shared with its backbone"
    return text + f"; {won}/{lost}, p={mcnemar_exact(won, lost):.2g}"


def _recipe_table(recipe: str, rows: list[dict], tasks: list[str]) -> list[str]:
    by = {(policy_of(e), e["method"], e["task"]): e for e in rows}
    out = [
        f"### Strict success by backbone: `{recipe}`",
        "",
        "| backbone | method | " + " | ".join(tasks) + " | Average |",
        "|" + " --- |" * (len(tasks) + 3),
    ]
    for policy in policy_order(policy_of(e) for e in rows):
        methods = method_order(m for (p, m, _) in by if p == policy)
        for method in methods:
            cells, rates = [], []
            for task in tasks:
                e = by.get((policy, method, task))
                if e is None:
                    cells.append("-")
                    continue
                cells.append(_cell(e, by.get((policy, MethodName.BACKBONE, task))))
                rates.append(e["n_strict"] / e["trials"])
            average = f"{100 * sum(rates) / len(rates):.1f}" if rates else "-"
            out.append(f"| {policy} | {method} | " + " | ".join(cells) + f" | {average} |")
    return out + [""]


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


def _count(n: float | None) -> str:
    return NOT_RECORDED if n is None else f"{n / 1e6:.2f}M"


def _ms(seconds: float | None) -> str:
    return NOT_RECORDED if seconds is None else f"{1000 * seconds:.1f} ms"


def _minutes(seconds: float | None, cells: int) -> str:
    if seconds is None:
        return NOT_RECORDED
    return f"{seconds / 60:.1f} min ({cells} run{'s' if cells != 1 else ''})"


def _trial_mean(entries: list[dict], key: str) -> float | None:
    return _mean([o[key] for e in entries for o in e["outcomes"] if o.get(key) is not None])


def _costs(rows: list[dict]) -> list[str]:
    policies = policy_order(policy_of(e) for e in rows)
    added = [m for m in method_order(e["method"] for e in rows) if m != MethodName.BACKBONE]
    out = [
        "### Backbone costs",
        "",
        "Parameters and training wall time from each backbone's checkpoint (the mean over its "
        "training runs: one per recipe and task); backbone chunk: the mean wall time of one "
        "chunk's inference over every recorded trial (one torch thread); added: the mean "
        "wall time per chunk a method adds on top (the adapter's encoding and its 50 "
        f"residuals, the refiner's refinement). {NOT_RECORDED}: not recorded in the entries.",
        "",
        "| backbone | parameters | training | backbone chunk | "
        + " | ".join(f"added by {m}" for m in added)
        + " |",
        "|" + " --- |" * (len(added) + 4),
    ]
    for policy in policies:
        mine = [e for e in rows if policy_of(e) == policy]
        runs: dict[tuple[str, str], dict] = {}
        for e in mine:  # one backbone per recipe and task, whichever method's entry says it
            facts = e.get("backbone") or {}
            known = runs.setdefault((e["recipe"], e["task"]), {})
            known.update({k: v for k, v in facts.items() if v is not None})
        params = sorted({r["parameters"] for r in runs.values() if "parameters" in r})
        params_text = " / ".join(_count(p) for p in params) or NOT_RECORDED
        trained = [r["train_seconds"] for r in runs.values() if "train_seconds" in r]
        cells = [
            params_text,
            _minutes(_mean(trained), len(trained)),
            _ms(_trial_mean(mine, "chunk_seconds")),
        ]
        for method in added:
            of_method = [e for e in mine if e["method"] == method]
            cells.append(_ms(_trial_mean(of_method, "added_seconds")))
        out.append(f"| {policy} | " + " | ".join(cells) + " |")
    return out + [""]


def render_backbones(entries: list[dict]) -> str:
    """Markdown: one backbone x method table per recipe, then the backbones' costs."""
    rows = [e for e in entries if e.get("recipe")]
    if not rows:
        return "No recipe entries: the backbones' table reads vtb recipe's results.\n"
    tasks = task_columns((e["task"] for e in rows), TASK_ORDER)
    out = [
        "Cells: strict k/n (Wilson 95%, %); for a method on a backbone, then the seeds only "
        "it won / only its backbone (same policy, recipe and task) won, and the exact McNemar "
        "p. Average: the mean of the strict rates.",
        "",
    ]
    for recipe in sorted({e["recipe"] for e in rows}, key=recipe_order):
        out += _recipe_table(recipe, [e for e in rows if e["recipe"] == recipe], tasks)
    return "\n".join(out + _costs(rows))
