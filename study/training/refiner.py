"""A VLA-Touch-style chunk refiner, the paper's tactile-refinement baseline, sized for a CPU.

It refines each whole chunk once, at the backbone's rate, from the force reading at the start
of the chunk, with a stochastic-interpolant bridge from the backbone's chunk A0 to the
demonstrated chunk A1 = A0 + residual target:

    x_t = (1 - t) A0 + t A1 + gamma(t) z,  gamma(t) = sigma sqrt(t (1 - t)),  z ~ N(0, I)

A 1-D conditional U-Net f(x_t, t, c) predicts the bridge's endpoint A1 (as the offset from A0)
from the noisy interpolant; a refinement starts at x_0 = A0 and takes 10 deterministic steps
x <- x + dt (f - x) / (1 - t), the interpolant's mean velocity towards the predicted endpoint.
How it differs from VLA-Touch: one small U-Net predicting the endpoint (not three
34M-parameter ones for velocity, score and drift; the endpoint form keeps the loss bounded
near t = 0 and 1 on a small CPU budget), a deterministic sampler, and conditioning on the
joint state and the single force reading (no image features); actions are normalised by the
residual scale. The horizon is padded from
50 to 52 so the U-Net can halve it twice.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass(frozen=True)
class RefinerConfig:
    action_dim: int = 8
    force_dim: int = 7
    horizon: int = 50
    channels: int = 64
    cond_dim: int = 64
    sigma: float = 0.5
    """Noise scale of the bridge, in units of the residual scale."""
    steps: int = 10
    """Euler steps of a refinement."""

    def to_dict(self) -> dict:
        return asdict(self)


class _Block(nn.Module):
    """Conv - GroupNorm - Mish, modulated by FiLM from the conditioning vector."""

    def __init__(self, cin: int, cout: int, cond: int) -> None:
        super().__init__()
        self.conv = nn.Conv1d(cin, cout, 5, padding=2)
        self.norm = nn.GroupNorm(8, cout)
        self.film = nn.Linear(cond, 2 * cout)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        scale, shift = self.film(c)[..., None].chunk(2, dim=1)
        return nn.functional.mish(self.norm(self.conv(x)) * (1 + scale) + shift)


class ChunkRefiner(nn.Module):
    def __init__(self, cfg: RefinerConfig) -> None:
        super().__init__()
        self.cfg = cfg
        ch, cd = cfg.channels, cfg.cond_dim
        self.cond = nn.Sequential(
            nn.Linear(cfg.action_dim + cfg.force_dim + 1, cd), nn.Mish(), nn.Linear(cd, cd)
        )
        self.down1 = _Block(2 * cfg.action_dim, ch, cd)
        self.down2 = _Block(ch, 2 * ch, cd)
        self.mid = _Block(2 * ch, 2 * ch, cd)
        self.up2 = _Block(4 * ch, ch, cd)
        self.up1 = _Block(2 * ch, ch, cd)
        self.out = nn.Conv1d(ch, cfg.action_dim, 1)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)
        self.pad = (-cfg.horizon) % 4
        for name, dim in (("action_mean", cfg.action_dim), ("force_mean", cfg.force_dim)):
            self.register_buffer(name, torch.zeros(dim))
        for name, dim in (
            ("action_std", cfg.action_dim),
            ("force_std", cfg.force_dim),
            ("scale", cfg.action_dim),
        ):
            self.register_buffer(name, torch.ones(dim))

    def set_statistics(self, stats: dict) -> None:
        def t(v) -> torch.Tensor:
            return torch.as_tensor(v, dtype=torch.float32)

        self.action_mean.copy_(t(stats["chunk"]["mean"]))
        self.action_std.copy_(t(stats["chunk"]["std"]).clamp_min(1e-6))
        self.force_mean.copy_(t(stats["forces"]["mean"]))
        self.force_std.copy_(t(stats["forces"]["std"]).clamp_min(1e-6))
        self.scale.copy_(t(stats["target_abs_p99_contact"]).clamp_min(1e-4))

    def endpoint(
        self, x: torch.Tensor, a0: torch.Tensor, t: torch.Tensor, force: torch.Tensor
    ) -> torch.Tensor:
        """Predicted A1 - A0 in residual-scale units from x_t (B, H, A) (an offset from A0),
        the chunks a0 (B, H, A), times t (B,) and force readings (B, F)."""
        state = (a0[:, 0] - self.action_mean) / self.action_std
        c = self.cond(
            torch.cat([state, (force - self.force_mean) / self.force_std, t[:, None]], dim=-1)
        )
        h = torch.cat([x, (a0 - self.action_mean) / self.action_std], dim=-1).transpose(1, 2)
        h = nn.functional.pad(h, (0, self.pad), mode="replicate")
        d1 = self.down1(h, c)
        d2 = self.down2(nn.functional.avg_pool1d(d1, 2), c)
        m = self.mid(nn.functional.avg_pool1d(d2, 2), c)
        u2 = self.up2(torch.cat([nn.functional.interpolate(m, scale_factor=2), d2], 1), c)
        u1 = self.up1(torch.cat([nn.functional.interpolate(u2, scale_factor=2), d1], 1), c)
        return self.out(u1)[..., : self.cfg.horizon].transpose(1, 2)

    def bridge_loss(
        self, a0: torch.Tensor, residual: torch.Tensor, force: torch.Tensor, mask: torch.Tensor
    ) -> torch.Tensor:
        """Endpoint regression on the interpolant; ``residual`` = A1 - A0 (B, H, A); ``mask``
        (B, H) marks steps inside the episode."""
        target = (residual / self.scale).clamp(-3.0, 3.0)
        t = torch.rand(a0.shape[0], device=a0.device)
        tt = t[:, None, None]
        x = tt * target + self.cfg.sigma * torch.sqrt(tt * (1 - tt)) * torch.randn_like(target)
        err = (self.endpoint(x, a0, t, force) - target) ** 2
        return (err * mask[..., None]).sum() / mask.sum().clamp_min(1) / target.shape[-1]

    @torch.no_grad()
    def refine(self, a0: torch.Tensor, force: torch.Tensor) -> torch.Tensor:
        """The refined chunk (B, H, A) from chunks a0 (B, H, A) and force readings (B, F)."""
        x = torch.zeros_like(a0)
        n = self.cfg.steps
        for i in range(n):
            t = torch.full((a0.shape[0],), i / n, device=a0.device)
            x = x + (self.endpoint(x, a0, t, force) - x) / (n - i)  # dt / (1 - t) = 1 / (n - i)
        return a0 + x * self.scale
