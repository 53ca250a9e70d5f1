"""Settings of a residual-target dataset."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from core.errors import ConfigError
from dataset.contact import ContactDetector
from dataset.residuals.choices import Space, Target


@dataclass(frozen=True)
class ResidualConfig:
    """Alignment convention: a chunk predicted from the observation at frame t has its step k
    executed at frame t + latency + k, so its target is a_target[t + latency + k] - a_k."""

    target: Target = Target.DESIRED
    space: Space = Space.JOINT
    window: int = 50
    """n, force readings per window, ending at the sample's frame (inclusive)."""
    horizon: int = 50
    """H, actions per chunk (the backbone must predict at least this many)."""
    stride: int = 1
    """Frames between chunk starts."""
    latency: int = 0
    """Frames of simulated backbone inference latency between observation and step 0."""
    contact: ContactDetector = field(default_factory=ContactDetector)
    passive_weight: float = 1.0
    """Correction episodes (an export with ``intervening``): the share of the frames the
    operator did not correct that are kept as targets (seeded per episode); intervened frames
    are always kept. 1 keeps all, 0 trains on the corrections alone (as CR-DAgger does).
    Demonstrations (no ``intervening`` column) are never thinned."""

    def __post_init__(self) -> None:
        for name in ("window", "horizon", "stride"):
            if getattr(self, name) < 1:
                raise ConfigError(f"--{name} must be at least 1, got {getattr(self, name)}")
        if self.latency < 0:
            raise ConfigError(f"--latency must be at least 0, got {self.latency}")
        if not 0.0 <= self.passive_weight <= 1.0:
            raise ConfigError(f"--passive-weight must be in [0, 1], got {self.passive_weight}")

    def require_corrections(self, root: Path, features: dict) -> None:
        """A ``passive_weight`` below 1 thins correction episodes only: on a dataset without
        the ``intervening`` column it would do nothing, so it is refused, not recorded."""
        from dataset.features import INTERVENING  # OpenCV and the robot model: not for --help

        if self.passive_weight < 1.0 and INTERVENING not in features:
            raise ConfigError(
                f"--passive-weight {self.passive_weight}: {root} has no {INTERVENING} column "
                "(not an export of corrections), so every frame would be kept; drop "
                "--passive-weight"
            )
