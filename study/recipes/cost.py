"""What a recipe's data cost the operator: seconds demonstrating, labelling and intervening,
and the episodes thrown away, counted from the recordings themselves."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

from core.errors import InputFileError
from recorder.metadata import LABELLER
from recorder.reader import episode_files, read_episode


@dataclass(frozen=True)
class RecipeCost:
    """Operator time behind one recipe's training data, s, and its episode counts."""

    demo_seconds: float = 0.0
    """s the operator demonstrated (every demonstration recorded, kept or not)."""
    labelling_seconds: float = 0.0
    """s the operator rode a policy's rollout in shadow, labelling every frame."""
    intervention_seconds: float = 0.0
    """s the operator corrected a running policy (shared control)."""
    episodes: int = 0
    """Episodes recorded: demonstrations and rollouts."""
    thrown_away: int = 0
    """Demonstrations without strict success, which the export leaves out."""

    @property
    def operator_seconds(self) -> float:
        return self.demo_seconds + self.labelling_seconds + self.intervention_seconds

    @property
    def operator_hours(self) -> float:
        return self.operator_seconds / 3600.0

    def __add__(self, other: RecipeCost) -> RecipeCost:
        return RecipeCost(
            *(a + b for a, b in zip(asdict(self).values(), asdict(other).values(), strict=True))
        )

    def to_dict(self) -> dict[str, float | int]:
        return {**asdict(self), "operator_seconds": self.operator_seconds}

    @staticmethod
    def from_dict(data: dict) -> RecipeCost:
        """The inverse of :meth:`to_dict` (``operator_seconds`` is derived, not read)."""
        return RecipeCost(
            demo_seconds=float(data["demo_seconds"]),
            labelling_seconds=float(data["labelling_seconds"]),
            intervention_seconds=float(data["intervention_seconds"]),
            episodes=int(data["episodes"]),
            thrown_away=int(data["thrown_away"]),
        )


def recording_cost(paths: list[Path]) -> RecipeCost:
    """The cost of the finished recordings in ``paths`` (files or folders)."""
    total = RecipeCost()
    for path in episode_files(paths, include_partial=False, require=True):
        ep = read_episode(path, images=False)
        if ep.header is None or ep.outcome is None:
            raise InputFileError(path, "an incomplete recording has no cost to count")
        duration = ep.outcome.duration
        if ep.header.source == "teleop":
            total += RecipeCost(
                demo_seconds=duration, episodes=1, thrown_away=int(not ep.outcome.success_strict)
            )
        elif ep.header.policy.get(LABELLER):
            total += RecipeCost(labelling_seconds=duration, episodes=1)
        else:
            share = ep.outcome.intervened_fraction or 0.0
            total += RecipeCost(intervention_seconds=share * duration, episodes=1)
    return total
