"""``vtb diagnose``: why each recorded trial failed, as Markdown tables.

Each trial (an MCAP from ``vtb eval``, or a demonstration) is classified as success (strict),
missed (it never engaged its object, and the tool's positioning error at first contact or at
its hardest push is beyond what the task tolerates),
under-force (it touched, and its peak force stayed below the hidden requirement), over-force
(the safety reflex tripped, or the peak was far beyond the requirement), timeout (it ran to the
time limit with none of these) or other. The analysis reads the hidden parameters from each
recording's header and the simulator's true contact force, and says so in its output; policies
never see either.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

import numpy as np

from core.errors import ConfigError, InputFileError, UnknownNameError, require_output
from core.run.atomic_file import write_text_atomic
from recorder.reader import read_episode
from study.analysis.diagnose_rules import TaskRule, rule_for
from study.analysis.report import TASK_ORDER
from study.analysis.trial_features import CONTACT_N, JITTER_WINDOW, TrialFeatures, trial_features
from study.analysis.trial_inputs import refuse_incomplete, refuse_same_trial, trial_files


class Cause(StrEnum):
    SUCCESS = "success"
    MISSED = "missed"
    UNDER_FORCE = "under-force"
    OVER_FORCE = "over-force"
    TIMEOUT = "timeout"
    OTHER = "other"


def classify(f: TrialFeatures, rule: TaskRule) -> Cause:
    """The cause of one trial's outcome. Order matters: a trial stopped by the reflex is
    over-force wherever it touched; a miss explains the force that followed it. A trial that
    engaged its object (loose) did not miss it, wherever it first touched: a compliant tool
    that lands off the opening can still slide in."""
    if f.time_to_success is not None:
        return Cause.SUCCESS
    if f.reflex:
        return Cause.OVER_FORCE
    if f.onset is None:  # never touched anything
        return Cause.TIMEOUT if f.timed_out else Cause.OTHER
    off = [e for e in (f.position_error, f.peak_position_error) if e is not None]
    if not f.engaged and any(e > rule.tolerance for e in off):
        return Cause.MISSED
    if f.peak_force > rule.over_force_ratio * f.requirement:
        return Cause.OVER_FORCE
    if f.peak_force < f.requirement:
        return Cause.UNDER_FORCE
    return Cause.TIMEOUT if f.timed_out else Cause.OTHER


@dataclass(frozen=True)
class TrialDiagnosis:
    path: Path
    method: str
    """What drove the follower (``ep.header.source``): a policy's name or ``teleop``."""
    task: str
    features: TrialFeatures
    cause: Cause
    seed: int | None = None


def diagnose_file(path: Path) -> TrialDiagnosis:
    refuse_incomplete(path, True)  # a .partial name: still being written, or cut
    try:
        ep = read_episode(path, images=False)
    except InputFileError as exc:
        raise InputFileError(path, f"an incomplete or damaged trial ({exc.problem})") from None
    if ep.header is None:
        raise InputFileError(path, "no episode metadata: task and parameters unknown")
    refuse_incomplete(path, ep.outcome is not None)
    try:
        rule = rule_for(ep.header.task)
    except UnknownNameError as exc:
        raise InputFileError(path, str(exc)) from None
    features = trial_features(ep, rule)
    return TrialDiagnosis(
        path, ep.header.source, ep.header.task, features, classify(features, rule), ep.header.seed
    )


def _num(value: float | None, scale: float = 1.0) -> str:
    return "-" if value is None else f"{scale * value:.1f}"


def _order(d: TrialDiagnosis) -> tuple:
    task = TASK_ORDER.index(d.task) if d.task in TASK_ORDER else len(TASK_ORDER)
    return task, d.task, d.method


def render_diagnosis(rows: list[TrialDiagnosis]) -> str:
    """Markdown: causes per (method, task), then one row per trial."""
    causes = list(Cause)
    groups: dict[tuple[str, str], Counter] = {}
    for d in sorted(rows, key=_order):
        groups.setdefault((d.method, d.task), Counter())[d.cause] += 1
    lines = [
        "### Causes per method and task",
        "",
        "| Method | Task | Trials | " + " | ".join(causes) + " |",
        "| --- | --- | --- |" + " --- |" * len(causes),
    ]
    for (method, task), counts in groups.items():
        cells = " | ".join(str(counts[c]) for c in causes)
        lines.append(f"| {method} | {task} | {sum(counts.values())} | {cells} |")
    lines += [
        "",
        "### Command jitter in contact",
        "",
        "| Method | Task | Trials in contact | Median jitter (mm) | Range (mm) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for method, task in groups:
        values = [
            d.features.jitter
            for d in rows
            if (d.method, d.task) == (method, task) and d.features.jitter is not None
        ]
        if values:
            lines.append(
                f"| {method} | {task} | {len(values)} | {1000 * float(np.median(values)):.2f} "
                f"| {1000 * min(values):.2f}-{1000 * max(values):.2f} |"
            )
        else:
            lines.append(f"| {method} | {task} | 0 | - | - |")
    lines += [
        "",
        "### Per trial",
        "",
        "| File | Method | Task | Cause | Engaged | Contact onset (s) "
        "| Positioning error at contact / at peak (cm) | Peak / required force (N) "
        "| Time to success (s) | Jitter (mm) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for d in rows:
        f = d.features
        lines.append(
            f"| {d.path.name} | {d.method} | {d.task} | {d.cause} "
            f"| {'yes' if f.engaged else 'no'} | {_num(f.onset)} "
            f"| {_num(f.position_error, 100)} / {_num(f.peak_position_error, 100)} "
            f"| {f.peak_force:.1f} / {f.requirement:.1f} "
            f"| {_num(f.time_to_success)} | {_num(f.jitter, 1000)} |"
        )
    tolerances = ", ".join(
        f"{t} {100 * rule_for(t).tolerance:.1f} cm ({rule_for(t).requirement})"
        for t in dict.fromkeys(d.task for d in sorted(rows, key=_order))
    )
    lines += [
        "",
        "Analysis only, read from the recordings: the required force is each trial's hidden "
        "parameter (`header.hidden`) and forces are the simulator's true contact force; no "
        f"policy sees either. Contact: the task's contact flag or a true force above "
        f"{CONTACT_N:g} N. Engaged: the task's loose criterion held at some time. Positioning "
        "error: horizontal distance of the executed tool point from the visible target at "
        "first contact and at the peak push; a trial that never engaged is missed when either "
        "exceeds the tolerance (and the requirement used): "
        f"{tolerances}. Jitter: RMS frame-to-frame change of the desired tool height over the "
        f"first {JITTER_WINDOW:g} s of contact (30 Hz samples): how much the command chatters "
        "while pressing.",
        "",
    ]
    return "\n".join(lines)


def run_diagnose(trials: list[str | Path], out: str | Path | None = None) -> str:
    """Diagnose the trial files, folders (``*.mcap``) and eval JSON files (their trials), each
    trial once; return the Markdown and write it to ``out``, which must not exist (checked
    first)."""
    if out is not None:
        out = require_output("--out", out)
    folders = [p for p in map(Path, trials) if p.is_dir()]
    files = trial_files(list(trials))
    if not files:
        raise ConfigError(f"no trial recordings (*.mcap) in {', '.join(map(str, folders))}")
    rows = [diagnose_file(p) for p in files]
    refuse_same_trial([(d.path, d.method, d.task, d.seed) for d in rows])
    text = render_diagnosis(rows)
    if out is not None:
        write_text_atomic(out, text)
    return text
