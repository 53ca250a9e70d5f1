"""Synthetic episodes with known answers: a press with a planted force peak, a planted still
stretch and planted disturbance pushes, as :class:`EpisodeSignals`."""

from __future__ import annotations

import numpy as np

from dataset.quality.signals import EpisodeSignals, SourceKind

DT = 1.0 / 30.0


def press(
    *,
    duration: float = 10.0,
    contact: tuple[float, float] = (4.0, 8.0),
    peak: float = 40.0,
    stop: tuple[float, float] | None = None,
    ripple: float = 0.0,
    pushes: tuple[float, ...] = (),
    required: float | None = 30.0,
    task: str | None = "pump_bottle",
    episode_id: str = "synthetic_000000",
) -> EpisodeSignals:
    """An episode of ``duration`` s: the command descends at 10 mm/s, except (with ``stop``)
    from ``stop[0]`` to ``stop[1]`` s where it stands still; the pushing force is a triangle
    up to ``peak`` N over ``contact`` s plus a ``ripple`` N 10 Hz sine there; each of
    ``pushes`` is a 5 mm lateral raised-cosine push of 0.5 s starting at that time."""
    t = np.arange(0.0, duration, DT)
    speed = np.full(len(t), 0.01)
    if stop is not None:
        speed[(t >= stop[0]) & (t < stop[1])] = 0.0
    z = 0.3 - np.concatenate([[0.0], np.cumsum(speed[:-1] * DT)])
    desired = np.column_stack([np.full(len(t), 0.5), np.zeros(len(t)), z])
    a, b = contact
    mid = (a + b) / 2
    force = np.where((t >= a) & (t <= b), peak * (1 - np.abs(t - mid) / (mid - a)), 0.0)
    inside = (t > a + 0.3) & (t < b - 0.3)
    force = force + np.where(inside, ripple * np.sin(2 * np.pi * 10.0 * t), 0.0)
    wrench = np.zeros((len(t), 6))
    wrench[:, 2] = -force
    disturbance = None
    if pushes:
        disturbance = np.zeros((len(t), 3))
        for start in pushes:
            window = (t >= start) & (t < start + 0.5)
            phase = (t[window] - start) / 0.5
            disturbance[window, 0] = 0.005 * 0.5 * (1 - np.cos(2 * np.pi * phase))
    cue = np.clip((t - a) / (b - a), 0.0, 1.0)
    hidden = {"full_force": required} if required is not None else {}
    return EpisodeSignals(
        episode_id=episode_id,
        source=SourceKind.RECORDING,
        file=f"{episode_id}.mcap",
        index=None,
        task=task,
        time=t,
        wrench=wrench,
        desired=desired,
        executed=desired.copy(),
        operator="script",
        strict=True,
        loose=True,
        complete=True,
        duration=float(len(t) * DT),
        disturbance_spec="contact:0.005" if pushes else "",
        disturbance=disturbance,
        cue=cue,
        reflex_events=0,
        hidden=hidden,
        visible={"bottle_x": 0.5, "bottle_y": 0.0},
    )
