"""The seed's VLA backbones, offline: SmolVLA at tiny size through ``lerobot:PATH`` in
``vtb residuals`` and ``vtb eval``; of pi0 and pi0.5, why they cannot be tiny, and their
processors."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from dataset.backbones.registry import make_backbone
from dataset.features import STATE, image_key
from recorder.reader import read_episode
from vtb.cli import main

from .tiny_vla import PALIGEMMA_NAME, local_paligemma_tokenizer, tiny_smolvla


@pytest.fixture(autouse=True)
def offline(monkeypatch) -> None:
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")  # nothing may come from the hub


@pytest.fixture(scope="module")
def smolvla(exported, tmp_path_factory) -> Path:
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("HF_HUB_OFFLINE", "1")
        return tiny_smolvla(exported, tmp_path_factory.mktemp("smolvla"))


def test_tiny_smolvla_is_a_lerobot_checkpoint_with_processors(smolvla) -> None:
    config = json.loads((smolvla / "config.json").read_text())
    assert config["type"] == "smolvla" and Path(config["vlm_model_name"]).is_dir()
    steps = json.loads((smolvla / "policy_preprocessor.json").read_text())["steps"]
    tokenizer = next(s for s in steps if s["registry_name"] == "tokenizer_processor")
    assert tokenizer["config"]["tokenizer_name"] == config["vlm_model_name"]
    backbone = make_backbone(f"lerobot:{smolvla}")
    n = sum(p.numel() for p in backbone.policy.parameters())
    assert n < 1_000_000 and backbone.horizon == 50
    assert backbone.input_keys == {image_key("left"), image_key("wrist"), STATE}
    rng = np.random.default_rng(0)
    obs = {
        STATE: rng.normal(size=8),
        image_key("left"): rng.random((3, 48, 64)),
        image_key("wrist"): rng.random((3, 48, 64)),
        "task": "press the pump head of the bottle all the way down",
    }
    torch.manual_seed(1)
    chunk = backbone.predict_chunk(obs)
    assert chunk.shape == (50, 8) and np.isfinite(chunk).all()
    torch.manual_seed(1)
    other = backbone.predict_chunk({**obs, image_key("wrist"): np.zeros((3, 48, 64))})
    assert not np.allclose(chunk, other)  # it looks at the camera


def test_tiny_smolvla_through_residuals_and_a_two_trial_eval(smolvla, exported, tmp_path):
    res = tmp_path / "res"
    spec = f"lerobot:{smolvla}"
    assert (
        main(
            ["residuals", str(exported), "--backbone", spec, "--out", str(res)]
            + ["--stride", "30", "--quiet"]
        )
        == 0
    )
    manifest = json.loads((res / "manifest.json").read_text())
    assert str(smolvla.resolve()) in manifest["backbone"] and manifest["counts"]["samples"] > 0
    trials, results = tmp_path / "trials", tmp_path / "eval.json"
    argv = ["eval", "--task", "pump_bottle", "--backbone", spec, "--trials", "2", "--limit", "1"]
    assert main([*argv, "--out", str(trials), "--json", str(results)]) == 0
    (result,) = json.loads(results.read_text())
    assert result["method"] == "backbone" and result["trials"] == 2
    for outcome in result["outcomes"]:
        ep = read_episode(results.parent / outcome["file"], images=False)  # relative to it
        assert ep.complete and 0.9 < ep.time[-1] <= 1.0
        assert not np.allclose(ep.q_des[0], ep.q_des[-1])  # the chunk's actions were sent


def test_pi0_and_pi05_have_no_tiny_size() -> None:
    """Their sizes are fixed in lerobot's code: the config accepts only the variant names
    ``gemma_300m`` and ``gemma_2b`` (``get_gemma_config``); the PaliGemma vision tower is
    transformers' default SigLIP so400m projected to 2048 wide, so only the ``gemma_2b`` VLM
    (2048 wide) fits it, and a ``gemma_300m`` VLM (1024) fails at its first forward; the
    vocabulary is fixed at 257,152 tokens (the VLM's embedding and the expert's output layer).
    The smallest runnable one, a ``gemma_2b`` VLM and a ``gemma_300m`` expert, has 4.03B (pi0)
    and 4.14B (pi0.5) parameters; the smaller, unrunnable one is built here on the meta device."""
    from lerobot.policies.pi0.configuration_pi0 import PI0Config
    from lerobot.policies.pi0.modeling_pi0 import PI0Pytorch
    from lerobot.policies.pi05.configuration_pi05 import PI05Config
    from lerobot.policies.pi05.modeling_pi05 import PI05Pytorch

    for config_class, model_class in ((PI0Config, PI0Pytorch), (PI05Config, PI05Pytorch)):
        with pytest.raises(ValueError, match="paligemma_variant"):
            config_class(paligemma_variant="gemma_tiny")
        config = config_class(
            paligemma_variant="gemma_300m", action_expert_variant="gemma_300m", device="cpu"
        )
        with torch.device("meta"):
            model = model_class(config)
        paligemma = model.paligemma_with_expert.paligemma.config
        assert paligemma.vision_config.projection_dim == 2048  # image tokens, 2048 wide ...
        assert paligemma.text_config.hidden_size == 1024  # ... cannot join 1024-wide text
        assert paligemma.text_config.vocab_size == 257_152
        assert sum(p.numel() for p in model.parameters()) > 1.8e9


@pytest.mark.parametrize("kind", ["pi0", "pi05"])
def test_pi_processors_build_offline_with_a_local_tokenizer(kind, exported, tmp_path, monkeypatch):
    """lerobot's own processor factory names the hub's PaliGemma tokenizer; with a local folder
    of that name it builds, saves and reloads offline, and tokenizes the instruction."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDatasetMetadata
    from lerobot.policies.factory import make_pre_post_processors
    from lerobot.utils.feature_utils import dataset_to_policy_features

    monkeypatch.chdir(tmp_path)
    local_paligemma_tokenizer(tmp_path)
    meta = LeRobotDatasetMetadata("local/vtb", root=exported)
    features = dataset_to_policy_features(meta.features)
    config = PreTrainedConfig.get_choice_class(kind)(device="cpu", push_to_hub=False)
    config.input_features = {k: features[k] for k in (image_key("left"), STATE)}
    config.output_features = {"action": features["action"]}
    pre, post = make_pre_post_processors(config, dataset_stats=meta.stats)
    pre.save_pretrained(tmp_path / "ckpt")
    post.save_pretrained(tmp_path / "ckpt")
    saved = (tmp_path / "ckpt/policy_preprocessor.json").read_text()
    assert PALIGEMMA_NAME in saved
    pre, _ = make_pre_post_processors(config, pretrained_path=str(tmp_path / "ckpt"))
    batch = pre(
        {
            STATE: torch.zeros(1, 8),
            image_key("left"): torch.rand(1, 3, 48, 64),
            "task": ["press the pump head of the bottle all the way down"],
        }
    )
    tokens = batch["observation.language.tokens"]
    assert tokens.shape == (1, config.tokenizer_max_length)
    assert int(batch["observation.language.attention_mask"].sum()) >= 10  # the instruction's words
