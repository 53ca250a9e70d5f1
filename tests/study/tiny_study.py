"""The smallest study a test runs end to end: 2 demonstrations, 2 steps of every training, one
trial of one second, one worker."""

from __future__ import annotations

from study.study_config import StudyConfig


def tiny_study(tasks: tuple[str, ...], demos: int = 2, **settings) -> StudyConfig:
    """``StudyConfig`` at the tiny sizes; ``settings`` override any field (``methods``...)."""
    sizes = dict(
        demos=demos,
        trials=1,
        backbone_steps=2,
        adapter_steps=2,
        refiner_steps=2,
        workers=1,
        trial_limit=1.0,
    )
    return StudyConfig(tasks=tasks, **{**sizes, **settings})
