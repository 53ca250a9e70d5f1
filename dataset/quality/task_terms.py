"""What the task itself defines for an episode: the force it needs and its completion.

Both come from the task module (``teleop/tasks/``): ``Task.required_force`` names the hidden
parameter that is the needed force, and the operator plan's ``done_cue`` is the visible
completion at which the task counts as done. Hidden parameters are read for analysis only.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from dataset.quality.signals import EpisodeSignals
from teleop.tasks.registry import TASKS


@dataclass(frozen=True)
class TaskTerms:
    required_force: float | None
    """N; None when unknown, with ``required_note`` saying why."""
    required_note: str
    done_cue: float | None
    """The completion (0..1 of the visible cue) the task counts as done; None when unknown."""


@cache
def _task(name: str):
    return TASKS.create(name)


def task_terms(signals: EpisodeSignals) -> TaskTerms:
    """The episode's required force and completion, or why they are unknown."""
    if signals.task is None or signals.hidden is None:
        return TaskTerms(None, "an export holds no hidden parameters", None)
    if signals.task not in TASKS:
        return TaskTerms(None, f"task {signals.task!r} is not registered", None)
    task = _task(signals.task)
    done = None
    if signals.visible is not None:
        try:
            done = float(task.plan(signals.visible).done_cue)
        except KeyError:
            done = None
    key = task.required_force
    if key is None:
        return TaskTerms(None, f"task {signals.task} defines no required force", done)
    if key not in signals.hidden:
        return TaskTerms(None, f"the recording has no hidden parameter {key!r}", done)
    return TaskTerms(float(signals.hidden[key]), "", done)
