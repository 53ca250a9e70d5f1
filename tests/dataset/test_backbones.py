"""Backbones: a small lerobot policy saved locally, loaded through ``lerobot:PATH``."""

import numpy as np
import pytest
import torch

from core.errors import InputFileError, UnknownNameError
from dataset.backbones.registry import BACKBONE_KINDS, make_backbone
from dataset.features import ENV_STATE, STATE

from .small_act import small_act


@pytest.fixture(scope="module")
def saved_policy(exported, tmp_path_factory):
    policy, pre, post = small_act(exported)
    folder = tmp_path_factory.mktemp("policy")
    policy.save_pretrained(folder)
    pre.save_pretrained(folder)
    post.save_pretrained(folder)
    return folder, policy, pre, post


def test_lerobot_backbone_matches_the_policy(saved_policy) -> None:
    folder, policy, pre, post = saved_policy
    backbone = make_backbone(f"lerobot:{folder}")
    assert backbone.horizon == 50 and backbone.input_keys == {STATE, ENV_STATE}
    obs = {STATE: np.linspace(-1, 1, 8), ENV_STATE: np.array([0.5, 0.0]), "task": "press"}
    chunk = backbone.predict_chunk(obs)
    assert chunk.shape == (50, 8) and np.isfinite(chunk).all()
    policy.eval()
    with torch.inference_mode():
        batch = pre(
            {
                STATE: torch.tensor(obs[STATE], dtype=torch.float32)[None],
                ENV_STATE: torch.tensor(obs[ENV_STATE], dtype=torch.float32)[None],
                "task": ["press"],
            }
        )
        direct = post(policy.predict_action_chunk(batch))[0].numpy()
    assert np.allclose(chunk, direct, atol=1e-5)


def test_backbone_specs(tmp_path) -> None:
    assert make_backbone("hold:10").predict_chunk({STATE: np.ones(8)}).shape == (10, 8)
    with pytest.raises(UnknownNameError, match="hold, lerobot"):
        make_backbone("smolvla:x")
    with pytest.raises(InputFileError, match="not a lerobot policy checkpoint"):
        make_backbone(f"lerobot:{tmp_path}")
    assert BACKBONE_KINDS.names() == ["hold", "lerobot"]
