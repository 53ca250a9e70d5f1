"""lerobot's Diffusion Policy: a 1-D conditional U-Net that denoises the action chunk,
sampled with DDIM in few steps so that a chunk costs far less than the motion it covers.

Conditioned on one observation of the joint state and the visible scene state (as ACT is),
not on images: a ResNet image encoder trained from scratch on 50 demonstrations costs about a
second a step on these cores (``docs/backbones.md``), and the state holds what the images show.
The U-Net's horizon is the chunk rounded up to its downsampling factor; the first
``chunk_size`` steps are played.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from study.training.backbones.policy import BackbonePolicy

if TYPE_CHECKING:
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.configs.types import PolicyFeature

    from study.training.backbone_train_config import BackboneTrainConfig


def horizon_for(chunk: int, levels: int) -> int:
    """The smallest multiple of ``2**levels`` that holds ``chunk`` steps."""
    factor = 2**levels
    return -(-chunk // factor) * factor


class DiffusionPolicy(BackbonePolicy):
    name = "diffusion"
    about = "lerobot Diffusion Policy, U-Net widths 32-64-128 (1.1M parameters), 10 DDIM steps"
    default_steps = 6000

    def config(
        self, cfg: BackboneTrainConfig, features: dict[str, PolicyFeature], support: Path
    ) -> PreTrainedConfig:
        from lerobot.policies.diffusion.configuration_diffusion import DiffusionConfig

        size = cfg.diffusion
        horizon = horizon_for(cfg.chunk_size, len(size.down_dims))
        diffusion = DiffusionConfig(
            n_obs_steps=1,
            horizon=horizon,
            n_action_steps=cfg.chunk_size,
            drop_n_last_frames=horizon - cfg.chunk_size,
            down_dims=tuple(size.down_dims),
            kernel_size=size.kernel_size,
            n_groups=size.groups,
            diffusion_step_embed_dim=size.step_embed_dim,
            noise_scheduler_type="DDIM",
            num_train_timesteps=size.train_timesteps,
            num_inference_steps=size.inference_steps,
            pretrained_backbone_weights=None,
            device="cpu",
            push_to_hub=False,
            optimizer_lr=cfg.lr,
        )
        diffusion.input_features = {k: features[k] for k in self.inputs(features)}
        return diffusion
