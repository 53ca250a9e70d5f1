"""PRIVILEGED bound: the residual adapter given the episode's hidden contact parameters.

The same encoders (chunk, force window), step embedding and bounded decoder as VT-Bridge
(``adapter.model.ResidualAdapter``); the decoder also reads an embedding of the episode's
hidden parameters (``study.training.hidden_params``), normalised by their mean and standard
deviation over the residual set. It bounds what any encoding of force could reveal about the
contact: no deployable policy sees these parameters, so it is never a method to deploy.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from adapter.checkpoint import adapter_config_of, load_weights
from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter, decoder_mlp
from core.errors import ConfigError, InputFileError
from core.run.run_folder import latest_checkpoint, load_run_config

PRIVILEGED_KEY = "privileged"
"""The section of a run's ``config.json`` that marks it privileged and names its inputs."""
HIDDEN_EMBED = 32
"""Width of the hidden-parameter embedding appended to the decoder's input."""


class PrivilegedResidualAdapter(ResidualAdapter):
    """a_res = MLP([z_a; z_f; e_k; a_k; e_h]), e_h = GELU(W h_norm), h (P,) hidden values."""

    def __init__(
        self, cfg: AdapterConfig, hidden_names: tuple[str, ...], embed_dim: int = HIDDEN_EMBED
    ) -> None:
        super().__init__(cfg)
        if not hidden_names or embed_dim < 1:
            raise ConfigError("the privileged adapter needs hidden parameters and embed_dim >= 1")
        self.hidden_names = tuple(hidden_names)
        p = len(self.hidden_names)
        self.hidden_embedding = nn.Sequential(nn.Linear(p, embed_dim), nn.GELU())
        width = self.decoder[0].in_features + embed_dim
        self.decoder = decoder_mlp(width, cfg)  # zero output layer: the identity at start
        self.register_buffer("hidden_mean", torch.zeros(p))
        self.register_buffer("hidden_std", torch.ones(p))

    def set_hidden_statistics(self, values: np.ndarray) -> None:
        """Normalisation from the hidden vectors (E, P) of the residual set's episodes; a
        constant parameter is divided by 1 instead of 0."""
        values = np.asarray(values, dtype=float).reshape(-1, len(self.hidden_names))
        std = values.std(0)
        self.hidden_mean.copy_(torch.as_tensor(values.mean(0), dtype=torch.float32))
        self.hidden_std.copy_(torch.as_tensor(np.where(std > 1e-9, std, 1.0), dtype=torch.float32))

    def residual(
        self,
        z_a: torch.Tensor,
        forces: torch.Tensor,
        step: torch.Tensor,
        action: torch.Tensor,
        hidden: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """a_res (B, A) as the adapter's, plus ``hidden`` (B, P) raw hidden values: required."""
        if hidden is None:
            raise ConfigError("the privileged residual needs the episode's hidden parameters")
        if hidden.shape != (z_a.shape[0], len(self.hidden_names)):
            raise ConfigError(
                f"hidden parameters of shape {tuple(hidden.shape)}, expected "
                f"({z_a.shape[0]}, {len(self.hidden_names)}) for {list(self.hidden_names)}"
            )
        parts = self.decoder_inputs(z_a, forces, step, action)
        parts.append(self.hidden_embedding((hidden - self.hidden_mean) / self.hidden_std))
        return self.bounded(parts)

    def forward(
        self,
        chunks: torch.Tensor,
        group: torch.Tensor,
        forces: torch.Tensor,
        step: torch.Tensor,
        hidden: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Training form of ``ResidualAdapter.forward`` with ``hidden`` (B, P) per sample."""
        z_a = self.encode_chunk(chunks)[group]
        return self.residual(z_a, forces, step, chunks[group, step], hidden)


def load_privileged_adapter(run: str | Path) -> PrivilegedResidualAdapter:
    """The privileged adapter of a run (its latest checkpoint), in eval mode."""
    run = Path(run)
    config = load_run_config(run)
    info = config.get(PRIVILEGED_KEY)
    if not info:
        raise InputFileError(run, "not a privileged-residual run (no 'privileged' section)")
    try:
        names, embed_dim = tuple(info["hidden_names"]), int(info["embed_dim"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(run / "config.json", f"a damaged privileged section ({exc})") from None
    model = PrivilegedResidualAdapter(adapter_config_of(run, config), names, embed_dim)
    folder = latest_checkpoint(run)
    if folder is None:
        raise InputFileError(run, "has no checkpoint yet")
    load_weights(model, folder)
    return model.eval()
