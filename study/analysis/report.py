"""The study's tables from evaluation JSON files: strict and loose success, conditional
completion, each cell with its count and Wilson 95% interval, and the exact McNemar test of every
method against the backbone (or the methods named) on the seeds both ran."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from core.errors import ConfigError, OutputExistsError
from core.run.atomic_file import write_text_atomic
from study.analysis.backbone_table import policy_of, policy_order, render_backbones
from study.analysis.entry_checks import require_costs
from study.analysis.recipe_table import render_recipes
from study.analysis.result_loader import load_result_entries
from study.analysis.stats import mcnemar_exact, wilson_interval
from study.analysis.task_columns import task_columns
from study.analysis.two_pools import render_two_pools
from study.training.backbones.registry import DEFAULT_POLICY

TASK_ORDER = ["pump_bottle", "clean_whiteboard", "insert_plug", "flip_rocker_switch"]
BASELINE = "backbone"
"""The method every other one is paired against by default."""

Counts = Callable[[dict], tuple[int, int] | None]
"""(successes k, trials n) of one entry, or None where the rate is undefined."""


def load_results(paths: list[str | Path]) -> list[dict]:
    """Entries of every file, in order, each checked whole by the typed loader
    (:mod:`study.analysis.result_loader`)."""
    return [entry.as_dict() for entry in load_result_entries(paths)]


def _cell(k: int, n: int) -> str:
    """``40.0 (8/20, 21.9-61.3)``: the rate, the count and its Wilson 95% interval, in %."""
    ci = wilson_interval(k, n)
    return f"{100 * k / n:.1f} ({k}/{n}, {100 * ci.low:.1f}-{100 * ci.high:.1f})"


def _table(entries: list[dict], counts: Counts, title: str) -> list[str]:
    tasks = task_columns((e["task"] for e in entries), TASK_ORDER)
    methods = list(dict.fromkeys(e["method"] for e in entries))
    cells = {(e["method"], e["task"]): e for e in entries}
    lines = [
        f"### {title}",
        "",
        "| Method | " + " | ".join(tasks) + " | Average |",
        "| --- |" + " --- |" * (len(tasks) + 1),
    ]
    for m in methods:
        row, rates = [], []
        for t in tasks:
            kn = counts(cells[(m, t)]) if (m, t) in cells else None
            row.append("-" if kn is None else _cell(*kn))
            if kn is not None:
                rates.append(kn[0] / kn[1])
        avg = f"{100 * sum(rates) / len(rates):.1f}" if rates else "-"
        lines.append(f"| {m} | " + " | ".join(row) + f" | {avg} |")
    return lines + [""]


def _discordant(entry: dict, base: dict, key: str) -> tuple[int, int, int]:
    """(shared seeds, seeds only ``entry`` passed on ``key``, seeds only ``base`` passed)."""
    mine = {o["seed"]: bool(o[key]) for o in entry.get("outcomes", [])}
    theirs = {o["seed"]: bool(o[key]) for o in base.get("outcomes", [])}
    shared = mine.keys() & theirs.keys()
    only_mine = sum(mine[s] and not theirs[s] for s in shared)
    only_theirs = sum(theirs[s] and not mine[s] for s in shared)
    return len(shared), only_mine, only_theirs


def _paired_table(entries: list[dict], reference: str = BASELINE) -> list[str]:
    """Each method against ``reference`` on the same task, over the seeds both ran."""
    title = f"### Paired against {reference}: exact McNemar test on shared seeds"
    base = {e["task"]: e for e in entries if e["method"] == reference}
    pairs = [e for e in entries if e["method"] != reference and e["task"] in base]
    columns = task_columns((e["task"] for e in pairs), TASK_ORDER)
    pairs.sort(key=lambda e: columns.index(e["task"]))
    if not pairs:
        return [title, "", f"No method shares a task with one named {reference!r}.", ""]
    lines = [
        title,
        "",
        f"| Method | Task | Shared seeds | Strict: only method / only {reference} | p strict "
        f"| Loose: only method / only {reference} | p loose |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for e in pairs:
        row = [e["method"], e["task"]]
        for key in ("strict", "loose"):
            shared, only_mine, only_base = _discordant(e, base[e["task"]], key)
            if key == "strict":
                row.append(str(shared))
            p = f"{mcnemar_exact(only_mine, only_base):.3g}" if shared else "-"
            row += [f"{only_mine} / {only_base}", p]
        lines.append("| " + " | ".join(row) + " |")
    note = (
        "Two-sided exact McNemar test: a binomial test of the discordant seeds (one method "
        "succeeded, the other did not); p = 1 when there are none, - without shared seeds."
    )
    return lines + ["", note, ""]


def require_against(entries: list[dict], against: tuple[str, ...]) -> None:
    """Every method ``--against`` names has an entry."""
    known = sorted({e["method"] for e in entries})
    unknown = [m for m in against if m not in known]
    if unknown or not against:
        raise ConfigError(
            f"--against {' '.join(against)}: no entry has method "
            f"{', '.join(unknown) or '(none named)'}; the entries' methods: {', '.join(known)}"
        )


def render_report(entries: list[dict], against: tuple[str, ...] | None = None) -> str:
    """Markdown: three rate tables (cells: %, k/n and Wilson 95% interval) and the paired test
    of every method against each method named in ``against`` (default: the backbone; a named
    method must have results)."""
    if against is None:
        against = (BASELINE,)
    else:
        require_against(entries, against)
    strict = _table(
        entries,
        lambda e: (e["n_strict"], e["trials"]) if e["trials"] else None,
        "Strict success rate SR_strict (%)",
    )
    loose = _table(
        entries,
        lambda e: (e["n_loose"], e["trials"]) if e["trials"] else None,
        "Loose success rate SR_loose (%)",
    )
    rho = _table(
        entries,
        lambda e: (e["n_strict"], e["n_loose"]) if e["n_loose"] else None,
        "Conditional completion rate rho_sl = N_strict / N_loose (%)",
    )
    trials = ", ".join(f"{e['method']}/{e['task']}: {e['trials']}" for e in entries)
    return "\n".join(
        [
            *strict,
            *loose,
            *rho,
            "Cells: rate (k/n, Wilson 95% interval), in %. Average: the mean of the rates.",
            "",
            *(line for reference in against for line in _paired_table(entries, reference)),
            f"Trials per cell: {trials}.",
            "",
        ]
    )


def render_recipes_by_policy(recipes: list[dict]) -> str:
    """The recipes' table per backbone policy (ACT's first, unheaded as before the policies),
    so that two policies' entries of one recipe never share a cell."""
    parts = []
    for policy in policy_order(policy_of(e) for e in recipes):
        mine = [e for e in recipes if policy_of(e) == policy]
        head = "" if policy == DEFAULT_POLICY else f"## Backbone policy: {policy}\n\n"
        parts.append(head + render_recipes(mine))
    return "\n".join(parts)


def write_report(
    paths: list[str | Path],
    out: str | Path,
    against: tuple[str, ...] | None = None,
    figure: str | Path | None = None,
    *,
    backbones: bool = False,
) -> list[Path]:
    """The tables into ``out`` and, with ``figure``, the demonstration-scaling figure; both
    outputs and the entries are checked before either is written. With ``backbones``: the
    backbones' table and the two-pool protocol over the recipe entries instead
    (:mod:`study.analysis.backbone_table`, :mod:`study.analysis.two_pools`). Returns what was
    written."""
    out = Path(out)
    for path in (out, figure):
        if path is not None and Path(path).exists():
            raise OutputExistsError(Path(path))
    checked = load_result_entries(paths)
    require_costs(checked)  # the recipes' table has a cost row per recipe and task
    entries = [entry.as_dict() for entry in checked]
    if backbones:
        if against is not None or figure is not None:
            raise ConfigError(
                "--backbones pairs each method with its own backbone: give no --against or "
                "--scaling-figure with it"
            )
        recipes = [e for e in entries if e.get("recipe")]
        if not recipes:
            raise ConfigError(
                f"--backbones: none of the {len(entries)} entries names a recipe; the table "
                "reads vtb recipe's results (OUT/results/TASK/*.json)"
            )
        text = render_backbones(recipes) + "\n" + render_two_pools(recipes)
        return [write_text_atomic(out, text)]
    if against is not None:
        require_against(entries, against)
    if figure is not None:
        from study.analysis.scaling_figure import require_scaling

        require_scaling(entries, Path(figure))
    plain = [e for e in entries if not e.get("recipe")]
    recipes = [e for e in entries if e.get("recipe")]
    text = render_report(plain, against) if plain else ""
    if recipes:  # collection recipes: their own table, paired with the same method at 50 demos
        text += ("\n" if text else "") + render_recipes_by_policy(recipes)
    written = [write_text_atomic(out, text)]
    if figure is not None:
        from study.analysis.scaling_figure import plot_scaling

        acts = [e for e in recipes if policy_of(e) == DEFAULT_POLICY]
        written.append(plot_scaling(acts, Path(figure)))
    return written
