"""The study's seed ranges, and the one check that keeps rollouts off the evaluation's."""

from __future__ import annotations

from core.errors import ConfigError

DEMO_SEED = 1000
EVAL_SEED = 100000
"""Evaluation seeds start far from the demonstration seeds: unseen variations. Every seed
above (validation's included) is the evaluation's."""


def require_clear_of_evaluation(what: str, first: int, count: int, kind: str = "rollout") -> None:
    """``kind`` seeds ``first .. first + count - 1`` (``what`` names the flags that set them)
    stay below ``EVAL_SEED``: no demonstration, correction or label is made on a variation the
    evaluation tries."""
    last = first + count - 1
    if last >= EVAL_SEED:
        raise ConfigError(
            f"{what}: {kind} seeds {first}..{last} would reach the evaluation seeds "
            f"({EVAL_SEED} on)"
        )
