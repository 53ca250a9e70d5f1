"""Tiny sizes of the backbone policies, so that a test trains one in seconds."""

from study.training.backbone_train_config import BackboneTrainConfig, DiffusionSize, SmolVLASize
from study.training.backbones.local_vlm import VlmSize

TINY = dict(steps=3, dim_model=32, heads=2, feedforward=64)
TINY_VLM = VlmSize(
    image=16, patch=8, vision_width=16, vision_layers=1, text_width=32, text_layers=2
)
SIZES = {
    "diffusion": DiffusionSize(down_dims=(16, 32), step_embed_dim=16, inference_steps=3),
    "smolvla": SmolVLASize(vlm=TINY_VLM, flow_steps=2),
}


def tiny_config(policy: str, **settings) -> BackboneTrainConfig:
    """``policy`` at its tiny size, ``settings`` over the tiny defaults."""
    sizes = {policy: SIZES[policy]} if policy in SIZES else {}
    return BackboneTrainConfig(**{**TINY, **settings}, policy=policy, **sizes)
