"""lerobot's ACT without its VAE: a transformer that regresses the 50-step chunk (0.67M
parameters at the default size)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from study.training.backbones.policy import BackbonePolicy

if TYPE_CHECKING:
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.configs.types import PolicyFeature

    from study.training.backbone_train_config import BackboneTrainConfig


class ActPolicy(BackbonePolicy):
    name = "act"
    about = "lerobot ACT, no VAE, 2 encoder layers of width 128 (0.67M parameters)"
    default_steps = 6000

    def config(
        self, cfg: BackboneTrainConfig, features: dict[str, PolicyFeature], support: Path
    ) -> PreTrainedConfig:
        from lerobot.policies.act.configuration_act import ACTConfig

        act = ACTConfig(
            chunk_size=cfg.chunk_size,
            n_action_steps=cfg.chunk_size,
            dim_model=cfg.dim_model,
            n_heads=cfg.heads,
            dim_feedforward=cfg.feedforward,
            n_encoder_layers=cfg.encoder_layers,
            n_decoder_layers=1,
            use_vae=False,
            pretrained_backbone_weights=None,
            device="cpu",
            push_to_hub=False,
            optimizer_lr=cfg.lr,
        )
        act.input_features = {k: features[k] for k in self.inputs(features)}
        return act
