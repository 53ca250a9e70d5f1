"""pi0 and pi0.5 offline: why they cannot be tiny, and their processors. (SmolVLA trains at
reduced size: ``tests/study/training/test_backbone_policies.py``.)"""

import pytest
import torch

from dataset.features import STATE, image_key

from .tiny_vla import PALIGEMMA_NAME, local_paligemma_tokenizer


@pytest.fixture(autouse=True)
def offline(monkeypatch) -> None:
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")  # nothing may come from the hub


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
