"""The demonstration-scaling figure: strict success against the number of plain demonstrations.

One panel per task, one line per method with Wilson 95% bars, demonstration counts on a log
axis; the other demonstration recipes (a disturbed ``...-50``) appear as open markers at their
count, so a recipe reads against how many plain demonstrations it is worth. DAgger rounds are
left out: their count is a round, not demonstrations.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: never needs a display
import matplotlib.pyplot as plt  # noqa: E402

from core.errors import ConfigError, OutputExistsError  # noqa: E402
from core.partial import partial_path  # noqa: E402
from study.analysis.recipe_table import PLAIN, TASK_ORDER, family_and_count  # noqa: E402
from study.analysis.stats import wilson_interval  # noqa: E402
from study.analysis.task_columns import task_columns  # noqa: E402

SUFFIXES = (".png", ".svg", ".pdf")
DODGE = 0.04
"""Relative x offset between the methods' series (log axis)."""
OTHER = 1.12
"""Relative x offset of another recipe's marker from the plain one at its count."""
DISTURBED = "disturb-"
"""How a disturbed recipe family's name starts (counted in demonstrations, as the plain)."""


def _demo_count(recipe: str) -> tuple[str, int] | None:
    family, count = family_and_count(recipe)
    return (family, count) if family == PLAIN or family.startswith(DISTURBED) else None


def _cells(entries: list[dict]) -> list[tuple[dict, tuple[str, int]]]:
    return [(e, c) for e in entries if e.get("recipe") and (c := _demo_count(e["recipe"]))]


def require_scaling(entries: list[dict], out: Path) -> None:
    """Refuse an output of another kind than ``SUFFIXES``, and entries that hold fewer than two
    plain demonstration counts (naming the recipes there are)."""
    if out.suffix.lower() not in SUFFIXES:
        raise ConfigError(f"{out}: a figure is one of {', '.join(SUFFIXES)}, not {out.suffix!r}")
    cells = _cells(entries)
    if len({n for _, (family, n) in cells if family == PLAIN}) < 2:
        have = ", ".join(sorted({e["recipe"] for e, _ in cells})) or "none"
        raise ConfigError(
            f"a scaling figure needs plain recipes at two demonstration counts, have: {have}"
        )


def plot_scaling(entries: list[dict], out: Path) -> Path:
    """Write the figure of the recipe ``entries`` to ``out`` (PNG, SVG or PDF by suffix)."""
    if out.exists():
        raise OutputExistsError(out)
    require_scaling(entries, out)
    cells = _cells(entries)
    counts = sorted({n for _, (family, n) in cells if family == PLAIN})
    tasks = task_columns((e["task"] for e, _ in cells), TASK_ORDER)
    methods = sorted({e["method"] for e, _ in cells})
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 4.4), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        for i, method in enumerate(methods):
            mine = [(e, c) for e, c in cells if e["task"] == task and e["method"] == method]
            plain = sorted(((c[1], e) for e, c in mine if c[0] == PLAIN), key=lambda x: x[0])
            dodge = 1.0 + DODGE * (i - (len(methods) - 1) / 2)  # bars side by side, not on top
            if plain:
                x = [n * dodge for n, _ in plain]
                _draw(ax, x, [e for _, e in plain], f"C{i}", method, "o-")
            for e, (family, n) in mine:
                if family != PLAIN:
                    label = f"{method}, {family}"
                    _draw(ax, [n * dodge * OTHER], [e], f"C{i}", label, "D", hollow=True)
        ax.set_xscale("log")
        ax.set_xticks(counts, [str(n) for n in counts])
        ax.minorticks_off()
        ax.set_ylim(-2, 102)
        ax.set_title(task)
        ax.set_xlabel("demonstrations")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("strict success (%)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=2, frameon=False)
    fig.tight_layout(rect=(0, 0.05 + 0.04 * ((len(labels) + 1) // 2), 1, 1))
    tmp = partial_path(out)
    fig.savefig(tmp, dpi=120, format=out.suffix.lstrip(".").lower())
    plt.close(fig)
    tmp.rename(out)
    return out


def _draw(ax, counts, entries, color, label, style, hollow=False) -> None:
    rates = [100 * e["n_strict"] / e["trials"] for e in entries]
    bounds = [wilson_interval(e["n_strict"], e["trials"]) for e in entries]
    low = [r - 100 * b.low for r, b in zip(rates, bounds, strict=True)]
    high = [100 * b.high - r for r, b in zip(rates, bounds, strict=True)]
    face = "none" if hollow else color
    ax.errorbar(
        counts, rates, yerr=[low, high], fmt=style, color=color, mfc=face, capsize=3, label=label
    )
