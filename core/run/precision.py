"""The precision a training computes its loss in, apart from the loop so that the command
line and the trainers' settings read it without loading torch."""

from __future__ import annotations

from enum import StrEnum

from core.errors import ConfigError
from core.run.processes import LEGACY_PROCESSES


class Precision(StrEnum):
    """The dtype a trainer's loss is computed in (the weights stay float32)."""

    FLOAT32 = "float32"
    BFLOAT16 = "bfloat16"

    @classmethod
    def parse(cls, value: str) -> Precision:
        try:
            return cls(value)
        except ValueError:
            known = ", ".join(p.value for p in cls)
            raise ConfigError(f"unknown precision {value!r}; known: {known}") from None


LEGACY_PRECISION = Precision.FLOAT32
"""The precision of a run whose stored settings name none (trained before the setting)."""


def stored_training(train: dict) -> dict:
    """A run's stored training settings, with :data:`LEGACY_PRECISION` and
    :data:`LEGACY_PROCESSES` where they name none: such a run resumes as it was trained."""
    return {"precision": LEGACY_PRECISION.value, "processes": LEGACY_PROCESSES, **train}
