"""Settings of the correction loop (``vtb dagger``), apart from the loop itself so that the
command line and the study's settings read them without loading torch."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from adapter.train_config import TrainConfig
from teleop.config import CameraConfig

if TYPE_CHECKING:
    from dataset.backbone import Backbone


@dataclass(frozen=True)
class DaggerConfig:
    """Settings of a correction loop; those that shape the data must not change on resume."""

    task: str
    adapter: Path
    """The adapter trained on demonstrations (round 0)."""
    rounds: int
    episodes: int
    """Corrected rollouts per round."""
    seed: int = 50000
    """Seed of round 1's first rollout; round r uses seed + (r - 1) * episodes onwards: apart
    from the study's demonstration (1000 on) and evaluation (100000 on) seeds, so no
    correction is made on a variation the evaluation tries."""
    max_duration: float = 40.0
    """s per rollout."""
    passive_weight: float = 1.0
    """See ``ResidualConfig.passive_weight``."""
    train: TrainConfig = field(default_factory=TrainConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)

    def identity(self, backbone: Backbone) -> dict:
        """What a resumed loop must share with the one it continues (``rounds`` may grow)."""
        return {
            "task": self.task,
            "backbone": backbone.id,
            "adapter": str(self.adapter),
            "episodes": self.episodes,
            "seed": self.seed,
            "max_duration": self.max_duration,
            "passive_weight": self.passive_weight,
            "steps": self.train.steps,
            "camera": asdict(self.camera),
        }
