"""Does a dataset's quality predict what it teaches? Dataset-level quality metrics (from
``vtb inspect`` of the recordings behind each recipe) against the learned policies' strict
success (the recipe table), as Spearman rank correlations per task and method.

With one dataset per recipe there are few points (8 a task at most: plain 25/50/100/200,
disturbed 50, three DAgger rounds): each correlation says its n, and its p-value is the exact
two-sided permutation test (every ordering of n <= 8 points), no asymptotics.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import ConfigError
from dataset.quality.inspection import Inspection
from dataset.quality.metrics import METRICS
from study.analysis.result_loader import ResultEntry

FLAGGED_SHARE = "flagged_share"
"""Share of a dataset's episodes with at least one outlier flag."""
STRICT_SHARE = "strict_share"
"""Share of a dataset's episodes that met the strict criterion."""
DATASET_METRICS: tuple[str, ...] = (*(m.name for m in METRICS), FLAGGED_SHARE, STRICT_SHARE)
"""Per dataset: the median of each episode metric, and the two shares."""
EXACT_UP_TO = 8
"""Points up to which the permutation test enumerates every ordering (8! = 40,320)."""


@dataclass(frozen=True)
class DatasetQuality:
    task: str
    recipe: str
    episodes: int
    values: dict[str, float | None]
    """Each of DATASET_METRICS; None when no episode has the metric."""


@dataclass(frozen=True)
class Correlation:
    task: str
    method: str
    metric: str
    n: int
    """Datasets with both the metric and a strict rate."""
    rho: float | None
    """Spearman's rank correlation; None when either side is constant or n < 3."""
    p: float | None
    """Exact two-sided permutation p-value; None when rho is, or n > EXACT_UP_TO."""


def parse_pool(text: str) -> tuple[str, str, Path]:
    """``TASK:RECIPE=FOLDER`` -> (task, recipe, folder)."""
    key, sep, folder = text.partition("=")
    task, colon, recipe = key.partition(":")
    if not (sep and colon and task and recipe and folder):
        raise ConfigError(f"--pool {text!r}: expected TASK:RECIPE=FOLDER")
    return task, recipe, Path(folder)


def dataset_quality(task: str, recipe: str, inspection: Inspection) -> DatasetQuality:
    rows = [e.row() for e in inspection.episodes]
    values: dict[str, float | None] = {}
    for spec in METRICS:
        present = [float(r[spec.name]) for r in rows if r[spec.name] is not None]
        values[spec.name] = float(np.median(present)) if present else None
    n = len(rows)
    values[FLAGGED_SHARE] = sum(bool(r["flags"]) for r in rows) / n if n else None
    values[STRICT_SHARE] = sum(bool(r["strict"]) for r in rows) / n if n else None
    return DatasetQuality(task, recipe, n, values)


def ranks(x: np.ndarray) -> np.ndarray:
    """Ranks from 1, ties given their mean rank."""
    order = np.argsort(x, kind="stable")
    out = np.empty(len(x))
    out[order] = np.arange(1, len(x) + 1)
    for value in np.unique(x):
        tied = x == value
        out[tied] = out[tied].mean()
    return out


def spearman(x: Iterable[float], y: Iterable[float]) -> float | None:
    a, b = ranks(np.asarray(list(x), float)), ranks(np.asarray(list(y), float))
    if len(a) < 3 or np.std(a) == 0 or np.std(b) == 0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def permutation_p(x: list[float], y: list[float]) -> float | None:
    """Share of the orderings of ``y`` whose |rho| reaches the observed |rho|."""
    observed = spearman(x, y)
    if observed is None or len(x) > EXACT_UP_TO:
        return None
    a, b = ranks(np.asarray(x, float)), ranks(np.asarray(y, float))
    perms = np.array(list(itertools.permutations(b)))
    a0, p0 = a - a.mean(), perms - perms.mean(axis=1, keepdims=True)
    rho = (p0 @ a0) / (np.linalg.norm(a0) * np.linalg.norm(p0, axis=1))
    return float(np.mean(np.abs(rho) >= abs(observed) - 1e-12))


def correlate(qualities: list[DatasetQuality], entries: list[ResultEntry]) -> list[Correlation]:
    """Per task and method: each dataset metric against the strict rate, over the recipes
    that have both a pool and an entry."""
    by_key = {(q.task, q.recipe): q for q in qualities}
    rates: dict[tuple[str, str], dict[str, float]] = {}
    for e in entries:
        if e.recipe is not None and (e.task, e.recipe) in by_key:
            rates.setdefault((e.task, e.method), {})[e.recipe] = e.n_strict / e.trials
    out = []
    for (task, method), by_recipe in sorted(rates.items()):
        for metric in DATASET_METRICS:
            pairs = [
                (v, rate)
                for recipe, rate in sorted(by_recipe.items())
                if (v := by_key[(task, recipe)].values.get(metric)) is not None
            ]
            x, y = [p[0] for p in pairs], [p[1] for p in pairs]
            rho = spearman(x, y)
            p = permutation_p(x, y) if rho is not None else None
            out.append(Correlation(task, method, metric, len(pairs), rho, p))
    return out


def _cell(value: float | None, digits: int = 2) -> str:
    return "-" if value is None or math.isnan(value) else f"{value:.{digits}f}"


def render(qualities: list[DatasetQuality], correlations: list[Correlation]) -> str:
    """Markdown: the datasets' metrics, then rho (p, n) per metric and method."""
    lines = [
        "## Datasets",
        "",
        "| task | recipe | episodes | " + " | ".join(DATASET_METRICS) + " |",
    ]
    lines.append("| --- " * (3 + len(DATASET_METRICS)) + "|")
    for q in sorted(qualities, key=lambda q: (q.task, q.recipe)):
        cells = [_cell(q.values[m], 3) for m in DATASET_METRICS]
        lines.append(f"| {q.task} | {q.recipe} | {q.episodes} | " + " | ".join(cells) + " |")
    groups = sorted({(c.task, c.method) for c in correlations})
    lines += ["", "## Spearman rho against strict success (exact permutation p, n datasets)", ""]
    lines.append("| metric | " + " | ".join(f"{t} {m}" for t, m in groups) + " |")
    lines.append("| --- " * (1 + len(groups)) + "|")
    table = {(c.task, c.method, c.metric): c for c in correlations}
    for metric in DATASET_METRICS:
        cells = []
        for task, method in groups:
            c = table[(task, method, metric)]
            cells.append(
                f"{_cell(c.rho)} (p {_cell(c.p)}, n {c.n})" if c.rho is not None else f"- (n {c.n})"
            )
        lines.append(f"| {metric} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
