"""The figures a diagnosis needs, read back from one recorded trial.

Analysis only: the force requirement comes from the recording's hidden parameters
(``ep.header.hidden``) and forces from the simulator's ground-truth contact wrench; no policy
ever sees either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import InputFileError
from recorder.recorded_episode import RecordedEpisode
from study.analysis.diagnose_rules import TaskRule

CONTACT_N = 3.0
"""N of true contact force at the tool that counts as touching (the residual dataset's
threshold), for touches the task's own contact flag does not see (the bottle's shoulder, the
socket's face, the table)."""
JITTER_WINDOW = 3.0
"""s after first contact over which the command's jitter is measured."""


@dataclass(frozen=True)
class TrialFeatures:
    """Per-trial figures; times in s from the episode start."""

    onset: float | None
    """s, first contact: the task reports contact with its object, or the true force at the tool
    exceeds CONTACT_N; None if the tool never touched anything."""
    position_error: float | None
    """m, horizontal distance of the executed tool point from the rule's aim point at onset."""
    peak_position_error: float | None
    """m, the same distance at the largest pushing force; None if the tool never pushed."""
    jitter: float | None
    """m, RMS of the frame-to-frame change of the desired tool height over the first
    JITTER_WINDOW s of contact (recorded samples, 30 Hz): how much the command chatters while
    pressing; None without contact or with fewer than 10 samples there."""
    engaged: bool
    """The task's loose criterion held at some time (the plug partly in, the head partly
    pressed, ...): the tool engaged its object, so its position did not stop it."""
    peak_force: float
    """N, the largest true pushing force (along -z, Franka sign), 0 if it never pushed."""
    requirement: float
    """N, the hidden force the task needs (the rule's hidden parameter)."""
    time_to_success: float | None
    """s, when the strict criterion first held; None if it never did."""
    reflex: bool
    """The safety reflex tripped."""
    timed_out: bool
    """The trial ran to its time limit (complete recordings only: False when unknown)."""


def trial_features(ep: RecordedEpisode, rule: TaskRule) -> TrialFeatures:
    """Figures of one episode under ``rule``; InputFileError if the header lacks a parameter."""
    if ep.header is None:
        raise InputFileError(ep.path, "no episode metadata: task and parameters unknown")
    visible, hidden = ep.header.visible, ep.header.hidden
    if rule.requirement not in hidden:
        have = ", ".join(sorted(hidden)) or "(none)"
        raise InputFileError(ep.path, f"no hidden parameter {rule.requirement!r} (has: {have})")
    if not set(rule.target) <= set(visible):
        have = ", ".join(sorted(visible)) or "(none)"
        raise InputFileError(ep.path, f"no visible target {rule.target} (has: {have})")
    force = ep.contact_wrench[:, :3]
    touching = ep.contact | (np.linalg.norm(force, axis=1) > CONTACT_N)
    first = np.flatnonzero(touching)
    onset = error = None
    if len(first):
        k = int(first[0])
        onset = float(ep.time[k])
        error = float(np.linalg.norm(ep.pose_executed[k, :2] - rule.aim(visible)))
    jitter = None
    if onset is not None:
        window = (ep.time >= onset) & (ep.time <= onset + JITTER_WINDOW)
        if window.sum() >= 10:
            jitter = float(np.sqrt(np.mean(np.diff(ep.pose_desired[window, 2]) ** 2)))
    push = -force[:, 2]
    peak = float(max(0.0, push.max(initial=0.0)))
    at_peak = None
    if peak > 0.0:
        k = int(np.argmax(push))
        at_peak = float(np.linalg.norm(ep.pose_executed[k, :2] - rule.aim(visible)))
    strict = np.flatnonzero(ep.strict)
    outcome = ep.outcome
    return TrialFeatures(
        onset=onset,
        position_error=error,
        peak_position_error=at_peak,
        jitter=jitter,
        engaged=bool(ep.loose.any()),
        peak_force=peak,
        requirement=float(hidden[rule.requirement]),
        time_to_success=float(ep.time[strict[0]]) if len(strict) else None,
        reflex=bool(outcome is not None and outcome.reflex)
        or any(e.kind == "safety_reflex" for e in ep.events),
        # An episode ends at strict success (trials), when its source finishes, or at the limit.
        timed_out=outcome is not None and not outcome.finished and not outcome.success_strict,
    )
