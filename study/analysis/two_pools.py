"""The two-pool protocol: a claim stands only when it replicates on a second pool of
demonstrations.

A recipe's pool is named by its first demo seed (``disturb-...-seed3000-50``; no ``-seedS``:
the study's pool at 1000). For each (task, backbone policy, recipe family without the pool
seed, method) the table gives each pool's strict count, the pooled trials with their Wilson
interval and the exact McNemar test over the pooled paired seeds, each seed paired within its
own pool (pool 1's seed 100000 with pool 1's, never with pool 2's). The comparison is:

- a method on a backbone (VT-Bridge, the refiner) against that backbone alone, same recipe;
- a backbone trained on disturbed demonstrations against the same backbone on the plain
  recipe of the same count (``demos-50``) from the same pool (other families, DAgger's rounds,
  make no claim of their own data here).

The claim ("VT-Bridge lifts this backbone", "disturbed data lifts this backbone") is shown
only when the pooled test is significant (p < ``ALPHA``) and every pool points the same way
(more seeds won than lost in each); otherwise "not shown". With one pool: "one pool".
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum

from study.analysis.backbone_table import (
    discordant,
    method_order,
    policy_of,
    policy_order,
    rate,
    strict_by_seed,
)
from study.analysis.recipe_table import PLAIN, TASK_ORDER, family_and_count, recipe_order
from study.analysis.stats import mcnemar_exact
from study.analysis.task_columns import task_columns
from study.methods.names import MethodName
from study.seeds import DEMO_SEED

ALPHA = 0.05
_POOL = re.compile(r"-seed(?P<seed>\d+)(?=-)")
ITS_BACKBONE = "its backbone"
DISTURBED = "disturb-"
"""How a disturbed recipe's name starts (``study.recipes.recipe.DemoRecipe.kind``)."""
CLAIMS = {MethodName.VT_BRIDGE: "VT-Bridge", MethodName.REFINER: "the VLA-Touch refiner"}
"""How a claim names a method (others by their table name)."""


class Verdict(StrEnum):
    SHOWN = "shown"
    NOT_SHOWN = "not shown"
    ONE_POOL = "one pool"
    NO_CLAIM = "-"
    """Nothing to compare with (the backbone on plain data)."""


def pool_of(recipe: str) -> tuple[str, int]:
    """(the recipe without its pool seed, the pool's first demo seed)."""
    m = _POOL.search(recipe)
    if m is None:
        return recipe, DEMO_SEED
    return recipe[: m.start()] + recipe[m.end() :], int(m["seed"])


def in_pool(family: str, pool: int) -> str:
    """The recipe name of ``family`` in ``pool``: ``demos-50`` in 3000 -> ``demos-seed3000-50``."""
    if pool == DEMO_SEED:
        return family
    head, _, count = family.rpartition("-")
    return f"{head}-seed{pool}-{count}"


@dataclass(frozen=True)
class PoolRow:
    """One (task, policy, family, method) across its pools."""

    task: str
    policy: str
    family: str
    method: str
    pools: tuple[tuple[int, int, int], ...]
    """(pool seed, strict k, trials n) per pool, by pool seed."""
    against: str | None
    """What the claim compares with ("its backbone", "demos-50"); None: no claim."""
    paired: tuple[tuple[int, int, int], ...]
    """(pool seed, seeds only this row won, seeds only the comparison won) per pool with both."""
    verdict: Verdict
    claim: str | None

    @property
    def pooled(self) -> tuple[int, int]:
        return sum(k for _, k, _ in self.pools), sum(n for _, _, n in self.pools)

    @property
    def won_lost(self) -> tuple[int, int]:
        return sum(w for _, w, _ in self.paired), sum(lo for _, _, lo in self.paired)

    @property
    def p(self) -> float | None:
        return mcnemar_exact(*self.won_lost) if self.paired else None


def _verdict(pools: int, paired: list[tuple[int, int, int]], against: str | None) -> Verdict:
    if against is None:
        return Verdict.NO_CLAIM
    if pools < 2 or len(paired) < 2:
        return Verdict.ONE_POOL
    won, lost = sum(w for _, w, _ in paired), sum(lo for _, _, lo in paired)
    ways = {(w > lo) - (w < lo) for _, w, lo in paired}
    significant = mcnemar_exact(won, lost) < ALPHA
    return Verdict.SHOWN if significant and len(ways) == 1 and 0 not in ways else Verdict.NOT_SHOWN


def _claim(method: str, won: int, lost: int) -> str:
    way = "lifts" if won >= lost else "lowers"
    what = "disturbed data" if method == MethodName.BACKBONE else CLAIMS.get(method, method)
    return f"{what} {way} this backbone"


def pool_rows(entries: list[dict]) -> list[PoolRow]:
    """The protocol's rows from recipe entries, by task, policy, family and method."""
    by: dict[tuple[str, str, str, str], dict[int, dict]] = {}
    exact = {(e["task"], policy_of(e), e["recipe"], e["method"]): e for e in entries}
    for e in entries:
        family, pool = pool_of(e["recipe"])
        by.setdefault((e["task"], policy_of(e), family, e["method"]), {})[pool] = e
    tasks = task_columns((k[0] for k in by), TASK_ORDER)
    policies = policy_order(k[1] for k in by)
    methods = method_order(k[3] for k in by)

    def order(key: tuple[str, str, str, str]) -> tuple:
        task, policy, family, method = key
        return (tasks.index(task), policies.index(policy), recipe_order(family),
                methods.index(method))  # fmt: skip

    rows = []
    for key in sorted(by, key=order):
        task, policy, family, method = key
        pools = by[key]
        against = _against(method, family)
        paired = []
        for pool in sorted(pools) if against is not None else ():
            recipe = pools[pool]["recipe"] if against == ITS_BACKBONE else in_pool(against, pool)
            base = exact.get((task, policy, recipe, MethodName.BACKBONE))
            if base is not None:
                shared, won, lost = discordant(strict_by_seed(pools[pool]), strict_by_seed(base))
                if shared:
                    paired.append((pool, won, lost))
        counts = tuple((p, pools[p]["n_strict"], pools[p]["trials"]) for p in sorted(pools))
        verdict = _verdict(len(pools), paired, against)
        won, lost = sum(w for _, w, _ in paired), sum(lo for _, _, lo in paired)
        claim = _claim(method, won, lost) if verdict is Verdict.SHOWN else None
        rows.append(
            PoolRow(task, policy, family, method, counts, against, tuple(paired), verdict, claim)
        )
    return rows


def _against(method: str, family: str) -> str | None:
    """What a row is compared with: its backbone alone for a method on one; for the backbone
    on disturbed demonstrations, the plain recipe of the same count; None otherwise (the plain
    backbone, or a family such as DAgger's rounds whose count is no demonstration count)."""
    if method != MethodName.BACKBONE:
        return ITS_BACKBONE
    name, count = family_and_count(family)
    return f"{PLAIN}-{count}" if name.startswith(DISTURBED) and count else None


def render_two_pools(entries: list[dict]) -> str:
    """Markdown: the protocol's table over the recipe entries."""
    rows = pool_rows([e for e in entries if e.get("recipe")])
    out = [
        "### Two pools: does the claim replicate?",
        "",
        "Strict k/n per pool (by its first demo seed), the pooled trials (Wilson 95%, %), "
        "the seeds only this row won / only the comparison won (paired within each pool; "
        "per pool, then pooled) and the pooled exact McNemar p. A claim is shown only when "
        f"p < {ALPHA} and every pool points the same way; one pool is not enough.",
        "",
        "| task | backbone | recipe | method | pools | pooled | against | won/lost per pool "
        "| pooled won/lost | p | verdict |",
        "|" + " --- |" * 11,
    ]
    for r in rows:
        pools = ", ".join(f"{seed}: {k}/{n}" for seed, k, n in r.pools)
        per_pool = ", ".join(f"{seed}: {w}/{lo}" for seed, w, lo in r.paired) or "-"
        won, lost = r.won_lost
        p = "-" if r.p is None else f"{r.p:.2g}"
        verdict = f"{r.verdict}: {r.claim}" if r.claim else str(r.verdict)
        if r.verdict is Verdict.NOT_SHOWN:
            verdict += " (pools disagree)" if r.p is not None and r.p < ALPHA else ""
        out.append(
            f"| {r.task} | {r.policy} | {r.family} | {r.method} | {pools} | {rate(*r.pooled)} "
            f"| {r.against or '-'} | {per_pool} | {f'{won}/{lost}' if r.paired else '-'} "
            f"| {p} | {verdict} |"
        )
    if len(out) == 8:
        out.append("| - | - | - | - | - | - | - | - | - | - | no recipe entries |")
    return "\n".join(out) + "\n"
