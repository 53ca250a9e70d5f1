"""The residual adapter (the paper's Methods): a_res = MLP([z_a; z_f; e_k; a_k]).

z_a encodes the whole chunk once (cache it for the chunk's H steps); z_f encodes the latest
force window every step, five consecutive readings to a token; e_k embeds the step index k,
because the cached z_a alone cannot say which step is being refined; a_k is the nominal action
of that step. Inputs are normalised with the dataset statistics; the output is bounded,
a_res = scale * tanh(y), with a per-dimension scale from the data, and its last layer starts at
zero: an untrained adapter is the identity (a_exe = a_k).
"""

from __future__ import annotations

import torch
from torch import nn

from adapter.config import AdapterConfig


class SequenceEncoder(nn.Module):
    """Linear embedding of patches of ``patch`` consecutive rows, a CLS token, learned
    positions and a transformer encoder."""

    def __init__(self, in_dim: int, length: int, cfg: AdapterConfig, patch: int = 1) -> None:
        super().__init__()
        self.patch = patch
        self.embed = nn.Linear(in_dim * patch, cfg.d_model)
        self.cls = nn.Parameter(torch.zeros(1, 1, cfg.d_model))
        self.position = nn.Parameter(torch.randn(1, length // patch + 1, cfg.d_model) * 0.02)
        layer = nn.TransformerEncoderLayer(
            cfg.d_model,
            cfg.heads,
            cfg.feedforward,
            cfg.dropout,
            batch_first=True,
            norm_first=True,
        )
        self.encoder = nn.TransformerEncoder(layer, cfg.layers, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(cfg.d_model)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, L, in_dim) normalised -> (B, d_model), the CLS output."""
        x = x.reshape(x.shape[0], x.shape[1] // self.patch, x.shape[2] * self.patch)
        tokens = torch.cat([self.cls.expand(x.shape[0], -1, -1), self.embed(x)], dim=1)
        tokens = tokens + self.position
        *early, last = self.encoder.layers
        for layer in early:
            tokens = layer(tokens)
        return self.norm(_cls_only(last, tokens))


def _cls_only(layer: nn.TransformerEncoderLayer, tokens: torch.Tensor) -> torch.Tensor:
    """A pre-norm encoder layer evaluated for the CLS query alone, (B, L, d) -> (B, d).

    Nothing reads the last layer's other L - 1 outputs, so computing them (L queries and L
    feed-forward rows) is wasted work: this gives the same CLS output at about 1/L of that
    layer's query and feed-forward cost, and the same gradients.
    """
    h = layer.norm1(tokens)
    attended = layer.self_attn(h[:, :1], h, h, need_weights=False)[0]
    x = tokens[:, :1] + layer.dropout1(attended)
    ff = layer.linear2(layer.dropout(layer.activation(layer.linear1(layer.norm2(x)))))
    return (x + layer.dropout2(ff))[:, 0]


def decoder_mlp(width: int, cfg: AdapterConfig) -> nn.Sequential:
    """The decoder MLP over ``width`` input features, its output layer zero-initialised (the
    adapter starts as the identity)."""
    decoder = nn.Sequential(
        nn.Linear(width, cfg.hidden),
        nn.GELU(),
        nn.Linear(cfg.hidden, cfg.hidden),
        nn.GELU(),
        nn.Linear(cfg.hidden, cfg.action_dim),
    )
    nn.init.zeros_(decoder[-1].weight)
    nn.init.zeros_(decoder[-1].bias)
    return decoder


class ResidualAdapter(nn.Module):
    def __init__(self, cfg: AdapterConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.action_encoder = SequenceEncoder(cfg.action_dim, cfg.horizon, cfg)
        self.force_encoder = SequenceEncoder(cfg.force_dim, cfg.window, cfg, cfg.force_patch)
        self.step_embedding = nn.Embedding(cfg.horizon, cfg.step_dim) if cfg.step_dim else None
        self.decoder = decoder_mlp(2 * cfg.d_model + cfg.step_dim + cfg.action_dim, cfg)
        self.register_buffer("action_mean", torch.zeros(cfg.action_dim))
        self.register_buffer("action_std", torch.ones(cfg.action_dim))
        self.register_buffer("force_mean", torch.zeros(cfg.force_dim))
        self.register_buffer("force_std", torch.ones(cfg.force_dim))
        self.register_buffer("scale", torch.ones(cfg.action_dim))
        """Per-dimension bound of the residual, in action units."""

    def set_statistics(self, stats: dict) -> None:
        """Normalisation and the residual bound from a residual dataset's ``stats.json``."""

        def t(values) -> torch.Tensor:
            return torch.as_tensor(values, dtype=torch.float32)

        self.action_mean.copy_(t(stats["chunk"]["mean"]))
        self.action_std.copy_(t(stats["chunk"]["std"]).clamp_min(1e-6))
        self.force_mean.copy_(t(stats["forces"]["mean"]))
        self.force_std.copy_(t(stats["forces"]["std"]).clamp_min(1e-6))
        self.scale.copy_(t(stats["target_abs_p99_contact"]).clamp_min(1e-4))

    def encode_chunk(self, chunk: torch.Tensor) -> torch.Tensor:
        """z_a (B, d_model) of chunks (B, H, action_dim); once per chunk."""
        return self.action_encoder((chunk - self.action_mean) / self.action_std)

    def residual(
        self, z_a: torch.Tensor, forces: torch.Tensor, step: torch.Tensor, action: torch.Tensor
    ) -> torch.Tensor:
        """a_res (B, action_dim) from z_a, force windows (B, n, force_dim), steps (B,) and the
        nominal actions a_k (B, action_dim)."""
        return self.bounded(self.decoder_inputs(z_a, forces, step, action))

    def decoder_inputs(
        self, z_a: torch.Tensor, forces: torch.Tensor, step: torch.Tensor, action: torch.Tensor
    ) -> list[torch.Tensor]:
        """[z_a, z_f, e_k, a_k normalised], each (B, ...): what the decoder reads (a subclass may
        append more)."""
        z_f = self.force_encoder((forces - self.force_mean) / self.force_std)
        parts = [z_a, z_f]
        if self.step_embedding is not None:
            parts.append(self.step_embedding(step))
        parts.append((action - self.action_mean) / self.action_std)
        return parts

    def bounded(self, parts: list[torch.Tensor]) -> torch.Tensor:
        """The decoder over the concatenated inputs, bounded: scale * tanh(y), (B, action_dim)."""
        return self.scale * torch.tanh(self.decoder(torch.cat(parts, dim=-1)))

    def forward(
        self, chunks: torch.Tensor, group: torch.Tensor, forces: torch.Tensor, step: torch.Tensor
    ) -> torch.Tensor:
        """Training form: G chunks (G, H, A) encoded once; sample i refines step ``step[i]`` of
        chunk ``group[i]`` with window ``forces[i]``; returns (B, A)."""
        z_a = self.encode_chunk(chunks)[group]
        return self.residual(z_a, forces, step, chunks[group, step])


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
