"""PRIVILEGED bound on the follower: the slow-fast policy with the privileged adapter, given the
trial's hidden parameters from its task variation. It is the only policy that may read them;
it refuses to run without them."""

from __future__ import annotations

import numpy as np
import torch

from adapter.policy import SlowFastPolicy
from core.errors import ConfigError
from dataset.backbone import Backbone
from study.training.privileged_adapter import PrivilegedResidualAdapter
from teleop.command_source import FollowerReadout


class _Conditioned:
    """The privileged adapter with one trial's hidden vector bound: the adapter's interface
    (``cfg``, ``encode_chunk``, ``residual``) as the slow-fast policy calls it."""

    def __init__(self, model: PrivilegedResidualAdapter, hidden: torch.Tensor) -> None:
        self.model, self.hidden, self.cfg = model, hidden, model.cfg

    def encode_chunk(self, chunk: torch.Tensor) -> torch.Tensor:
        return self.model.encode_chunk(chunk)

    def residual(
        self, z_a: torch.Tensor, forces: torch.Tensor, step: torch.Tensor, action: torch.Tensor
    ) -> torch.Tensor:
        hidden = self.hidden.expand(z_a.shape[0], -1)
        return self.model.residual(z_a, forces, step, action, hidden)


class PrivilegedPolicy(SlowFastPolicy):
    def __init__(self, backbone: Backbone, adapter: PrivilegedResidualAdapter, **kwargs) -> None:
        super().__init__(backbone, adapter, **kwargs)
        self.privileged = adapter
        self.hidden: np.ndarray | None = None
        """(P,) the trial's hidden values in ``adapter.hidden_names`` order, once bound."""

    def bind_hidden(self, hidden: dict[str, float]) -> None:
        """Give the trial's hidden parameters (the task variation's ``hidden``)."""
        names = self.privileged.hidden_names
        missing = [n for n in names if n not in hidden]
        if missing:
            raise ConfigError(f"the privileged residual needs hidden parameters {missing}")
        self.hidden = np.array([float(hidden[n]) for n in names])
        vector = torch.as_tensor(self.hidden[None], dtype=torch.float32)
        self.adapter = _Conditioned(self.privileged, vector)

    def reset(self, follower: FollowerReadout) -> None:
        if self.hidden is None:
            raise ConfigError("the privileged residual was given no hidden parameters")
        super().reset(follower)
