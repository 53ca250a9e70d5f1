"""``vtb tasks check``: is a task fit for recording and for the study?

The properties are :class:`Property`; each failure names the property and the seed. Episodes
run headless (no cameras) through :class:`Episode`, as ``vtb teleop`` runs them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

from teleop.config import TeleopConfig
from teleop.taskdev.check_report import CheckConfig, CheckReport, Finding, Property, Verdict
from teleop.taskdev.check_runs import (
    OperatorRun,
    SameVisible,
    TaskFactory,
    operator_run,
    plan_seen,
    replay_run,
)
from teleop.tasks.interface import describe_error

CUE_TOLERANCE = 1e-9
"""A monotone cue may fall by rounding, no more."""


class _Findings:
    def __init__(self, on_finding: Callable[[Finding], None] | None) -> None:
        self.items: list[Finding] = []
        self._on = on_finding

    def add(self, prop: Property, verdict: Verdict, detail: str, seed: int | None = None) -> None:
        finding = Finding(prop, verdict, detail, seed)
        self.items.append(finding)
        if self._on is not None:
            self._on(finding)


def check_task(
    factory: TaskFactory,
    config: CheckConfig | None = None,
    teleop: TeleopConfig | None = None,
    on_finding: Callable[[Finding], None] | None = None,
) -> CheckReport:
    """Run every property on ``config.seeds`` seeds; ``on_finding`` hears each verdict."""
    config = config or CheckConfig()
    teleop = teleop or TeleopConfig()
    found = _Findings(on_finding)
    name = factory().name
    seeds = config.seed_list
    runs = _operator_runs(factory, seeds, teleop, found)
    if runs:
        _operator(runs, len(seeds), config, found)
        _strict_loose(runs, teleop, found)
        _cue(runs, teleop, factory().cue_monotone, found)
    _plan_visible(factory, seeds, found)
    _variation_matters(factory, runs, seeds, config, teleop, found)
    if runs:
        _repeatable(factory, runs[0], teleop, found)
    return CheckReport(name, config, tuple(found.items))


def _operator_runs(
    factory: TaskFactory, seeds: list[int], teleop: TeleopConfig, found: _Findings
) -> list[OperatorRun]:
    runs = []
    for i, seed in enumerate(seeds):
        try:
            runs.append(operator_run(factory(), seed, teleop, keep_commands=True))
        except Exception as exc:  # the task's own code failed: name it and go on
            found.add(Property.BUILDS, Verdict.FAIL, describe_error(exc), seed)
        if i == 0 and not runs:
            break  # a task that cannot run its first seed will not run the others
    if len(runs) == len(seeds):
        found.add(Property.BUILDS, Verdict.PASS, f"{len(seeds)} seeds built and ran")
    return runs


def _operator(runs: list[OperatorRun], n: int, config: CheckConfig, found: _Findings) -> None:
    ok = [r for r in runs if r.result.success_strict]
    need = math.ceil(config.min_success * n - 1e-9)
    failed = [r for r in runs if not r.result.success_strict]
    detail = f"strict on {len(ok)}/{n} seeds (needs {need})"
    if len(ok) >= need:
        found.add(Property.OPERATOR, Verdict.PASS, detail)
        return
    for r in failed:
        res = r.result
        found.add(
            Property.OPERATOR,
            Verdict.FAIL,
            f"{detail}: this seed not strict (loose {'yes' if res.success_loose else 'no'}, "
            f"{'finished' if res.finished else 'timed out'} at {res.duration:.1f} s, "
            f"peak {res.peak_force:.1f} N)",
            r.seed,
        )


def _strict_loose(runs: list[OperatorRun], teleop: TeleopConfig, found: _Findings) -> None:
    for r in runs:
        bad = next((i for i, p in enumerate(r.progress) if p.strict and not p.loose), None)
        if bad is not None:
            found.add(
                Property.STRICT_LOOSE,
                Verdict.FAIL,
                f"strict without loose at {_when(bad, r, teleop)}",
                r.seed,
            )
    if not any(f.prop is Property.STRICT_LOOSE for f in found.items):
        found.add(Property.STRICT_LOOSE, Verdict.PASS, f"every sample of {len(runs)} seeds")


def _when(index: int, run: OperatorRun, teleop: TeleopConfig) -> str:
    if index == len(run.progress) - 1:
        return "the final verdict"
    return f"t = {index / teleop.sample_rate:.2f} s"


def _cue(runs: list[OperatorRun], teleop: TeleopConfig, monotone: bool, found: _Findings) -> None:
    failed = False
    for r in runs:
        cues = [p.phase_cue for p in r.progress]
        out = next((i for i, c in enumerate(cues) if not 0.0 <= c <= 1.0), None)
        if out is not None:
            failed = True
            found.add(
                Property.CUE,
                Verdict.FAIL,
                f"cue {cues[out]!r} outside 0..1 at {_when(out, r, teleop)}",
                r.seed,
            )
        elif monotone:
            fall = next(
                (i for i in range(1, len(cues)) if cues[i] < cues[i - 1] - CUE_TOLERANCE), None
            )
            if fall is not None:
                failed = True
                found.add(
                    Property.CUE,
                    Verdict.FAIL,
                    f"the task says its cue is monotone; it fell from {cues[fall - 1]:.4f} to "
                    f"{cues[fall]:.4f} at {_when(fall, r, teleop)}",
                    r.seed,
                )
    if not failed:
        kind = "in 0..1 and monotone" if monotone else "in 0..1 (not claimed monotone)"
        found.add(Property.CUE, Verdict.PASS, f"{kind} on {len(runs)} seeds")


def _plan_visible(factory: TaskFactory, seeds: list[int], found: _Findings) -> None:
    failed = False
    for i, seed in enumerate(seeds):
        other = seeds[(i + 1) % len(seeds)] if len(seeds) > 1 else seed + 1
        try:
            plan, variation = plan_seen(factory(), seed, None)
            swapped, _ = plan_seen(factory(), seed, other)
        except Exception as exc:  # the task's own code failed
            failed = True
            found.add(Property.PLAN_VISIBLE, Verdict.FAIL, describe_error(exc), seed)
            continue
        both = sorted(set(variation.visible) & set(variation.hidden))
        if both:
            failed = True
            found.add(
                Property.PLAN_VISIBLE,
                Verdict.FAIL,
                f"{', '.join(both)} both visible and hidden",
                seed,
            )
        if plan != swapped:
            failed = True
            changed = [
                f"{f.name} {getattr(plan, f.name)!r} -> {getattr(swapped, f.name)!r}"
                for f in dataclasses.fields(plan)
                if getattr(plan, f.name) != getattr(swapped, f.name)
            ]
            found.add(
                Property.PLAN_VISIBLE,
                Verdict.FAIL,
                f"the plan changed when only the hidden values under it did (those of seed "
                f"{other}): {'; '.join(changed)}",
                seed,
            )
    if not failed:
        found.add(
            Property.PLAN_VISIBLE,
            Verdict.PASS,
            f"the plan unchanged under other hidden values on {len(seeds)} seeds",
        )


def _variation_matters(
    factory: TaskFactory,
    runs: list[OperatorRun],
    seeds: list[int],
    config: CheckConfig,
    teleop: TeleopConfig,
    found: _Findings,
) -> None:
    prop = Property.VARIATION_MATTERS
    if not factory().hidden_defeats_replay:
        found.add(prop, Verdict.SKIP, "not claimed by the task (hidden_defeats_replay = False)")
        return
    if len(seeds) - 1 < config.min_replays:
        found.add(
            prop,
            Verdict.SKIP,
            f"not judged: needs at least {config.min_replays + 1} seeds, got {len(seeds)}",
        )
        return
    demo = next((r for r in runs if r.result.success_strict), None)
    if demo is None:
        found.add(prop, Verdict.SKIP, "not judged: no seed's operator succeeded to replay")
        return
    others = [s for s in seeds if s != demo.seed]
    visible = demo.result.variation.visible
    replayed = operated = 0
    for seed in others:
        try:
            replayed += replay_run(
                SameVisible(factory(), visible), seed, teleop, demo.commands
            ).success_strict
            operated += operator_run(
                SameVisible(factory(), visible), seed, teleop
            ).result.success_strict
        except Exception as exc:  # the task's own code failed on the pinned placement
            found.add(prop, Verdict.FAIL, describe_error(exc), seed)
            return
    n = len(others)
    allowed = math.floor((operated / n - config.replay_margin) * n + 1e-9)
    detail = (
        f"a replay of seed {demo.seed}'s leader trajectory succeeded on {replayed}/{n} seeds "
        f"({others[0]}-{others[-1]}, its visible placement, their own hidden values), the "
        f"operator on {operated}/{n}; the replay may succeed on at most {max(allowed, 0)}"
    )
    verdict = Verdict.PASS if replayed <= allowed else Verdict.FAIL
    found.add(prop, verdict, detail, None if verdict is Verdict.PASS else demo.seed)


def _repeatable(
    factory: TaskFactory, first: OperatorRun, teleop: TeleopConfig, found: _Findings
) -> None:
    try:
        again = operator_run(factory(), first.seed, teleop)
    except Exception as exc:  # the task's own code failed the second time
        found.add(Property.REPEATABLE, Verdict.FAIL, describe_error(exc), first.seed)
        return
    if again.digests == first.digests:
        found.add(
            Property.REPEATABLE,
            Verdict.PASS,
            f"{len(first.digests)} samples identical (without camera images)",
        )
        return
    differ = next(
        (i for i, (a, b) in enumerate(zip(first.digests, again.digests, strict=False)) if a != b),
        min(len(first.digests), len(again.digests)),
    )
    found.add(
        Property.REPEATABLE,
        Verdict.FAIL,
        f"two runs differ from sample {differ} (t = {differ / teleop.sample_rate:.2f} s; "
        f"{len(first.digests)} against {len(again.digests)} samples)",
        first.seed,
    )
