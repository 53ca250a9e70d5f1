"""A tiny lerobot ACT policy on an exported dataset, built with lerobot's own factories."""

from pathlib import Path

import torch

from dataset.features import ENV_STATE, STATE


def small_act(root: Path):
    """(policy, preprocessor, postprocessor) reading the state and the visible scene only."""
    from lerobot.datasets.lerobot_dataset import LeRobotDatasetMetadata
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.utils.feature_utils import dataset_to_policy_features

    meta = LeRobotDatasetMetadata("local/vtb", root=root)
    feats = dataset_to_policy_features(meta.features)
    cfg = ACTConfig(
        chunk_size=50,
        n_action_steps=50,
        dim_model=32,
        n_heads=2,
        dim_feedforward=64,
        n_encoder_layers=1,
        n_decoder_layers=1,
        use_vae=False,
        pretrained_backbone_weights=None,
        device="cpu",
        push_to_hub=False,
    )
    cfg.input_features = {k: feats[k] for k in (STATE, ENV_STATE)}
    torch.manual_seed(0)
    policy = make_policy(cfg, ds_meta=meta)
    pre, post = make_pre_post_processors(cfg, dataset_stats=meta.stats)
    return policy, pre, post
