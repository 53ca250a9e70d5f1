"""Adapter configuration: a frozen dataclass saved as JSON beside every checkpoint."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from core.errors import ConfigError


@dataclass(frozen=True)
class AdapterConfig:
    """Two transformer encoders (chunk, force window) and an MLP decoder.

    The default has 0.98M parameters for 8-D joint actions and 7-D torques.
    """

    action_dim: int = 8
    force_dim: int = 7
    horizon: int = 50
    """H, actions per chunk."""
    window: int = 50
    """n, force readings per window."""
    force_patch: int = 5
    """Consecutive force readings per force-encoder token: n / force_patch tokens (1: one token
    per reading). Five keeps the per-step residual within 0.5 ms on this CPU."""
    d_model: int = 128
    heads: int = 4
    layers: int = 2
    """Per encoder."""
    feedforward: int = 512
    step_dim: int = 64
    """Width of the learned embedding of the step index k in the chunk (0: no step input)."""
    hidden: int = 276
    """Width of the decoder's two hidden layers."""
    dropout: float = 0.0

    def __post_init__(self) -> None:
        if self.d_model % self.heads:
            raise ConfigError(f"d_model {self.d_model} must be divisible by heads {self.heads}")
        for name in ("action_dim", "force_dim", "horizon", "window", "layers", "hidden"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name} must be positive, got {getattr(self, name)}")
        if self.force_patch < 1 or self.window % self.force_patch:
            raise ConfigError(
                f"force_patch {self.force_patch} must be a positive divisor of window {self.window}"
            )

    def to_dict(self) -> dict:
        return asdict(self)

    @staticmethod
    def from_dict(data: dict) -> AdapterConfig:
        # Checkpoints written before force_patch existed had one token per reading.
        return AdapterConfig(**{"force_patch": 1, **data})
