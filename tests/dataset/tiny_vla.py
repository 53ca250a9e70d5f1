"""Tiny, offline VLA checkpoints from lerobot's own policy classes, with random weights.

SmolVLA reads its VLM's architecture and processor from ``vlm_model_name``, which may be a
local folder: here a SmolVLM config (1 vision layer, 2 text layers, 64 wide) and a processor
whose tokenizer is a word-level one built with ``tokenizers`` from the tasks' instructions.
pi0 and pi0.5 have no such knob (see ``test_vla_backbones``); what can be built of them here
is their processors, with a PaliGemma-style tokenizer built the same way.
"""

from __future__ import annotations

from pathlib import Path

import torch

from dataset.features import ACTION, STATE, image_key
from teleop.tasks.registry import TASKS

SMOLVLM_TOKENS = {
    "image_token": "<image>",
    "fake_image_token": "<fake_token_around_image>",
    "global_image_token": "<global-img>",
    "end_of_utterance_token": "<end_of_utterance>",
}
PALIGEMMA_NAME = "google/paligemma-3b-pt-224"
"""The tokenizer lerobot's pi0 and pi0.5 processor factories name (fixed in their code)."""


def word_tokenizer(special: list[str], extra: dict[str, str] | None = None):
    """A lower-casing word-level fast tokenizer over the tasks' instructions."""
    from tokenizers import Tokenizer, models, normalizers, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    words = sorted({w for n in TASKS.names() for w in TASKS.create(n).instruction.split()})
    vocab = {t: i for i, t in enumerate([*special, *words])}
    tok = Tokenizer(models.WordLevel(vocab, unk_token="<unk>"))
    tok.normalizer = normalizers.Lowercase()
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    return PreTrainedTokenizerFast(
        tokenizer_object=tok,
        pad_token="<pad>",
        unk_token="<unk>",
        bos_token="<bos>",
        eos_token="<eos>",
        extra_special_tokens=extra or {},
    )


def tiny_smolvlm(folder: Path) -> Path:
    """A local SmolVLM folder: config.json, processor and tokenizer (no weights)."""
    from transformers import SmolVLMConfig, SmolVLMProcessor
    from transformers.models.smolvlm.image_processing_smolvlm import SmolVLMImageProcessor
    from transformers.models.smolvlm.video_processing_smolvlm import SmolVLMVideoProcessor

    special = ["<pad>", "<unk>", "<bos>", "<eos>", "<|im_start|>", *SMOLVLM_TOKENS.values()]
    tokenizer = word_tokenizer(special, SMOLVLM_TOKENS)
    config = SmolVLMConfig(
        vision_config=dict(
            hidden_size=32,
            intermediate_size=64,
            num_hidden_layers=1,
            num_attention_heads=2,
            image_size=32,
            patch_size=16,
        ),
        text_config=dict(
            model_type="llama",
            hidden_size=64,
            intermediate_size=128,
            num_hidden_layers=2,
            num_attention_heads=4,
            num_key_value_heads=2,
            head_dim=16,
            vocab_size=len(tokenizer),
            max_position_embeddings=256,
        ),
        scale_factor=2,
        image_token_id=tokenizer.convert_tokens_to_ids("<image>"),
    )
    config.save_pretrained(folder)
    SmolVLMProcessor(
        image_processor=SmolVLMImageProcessor(),
        tokenizer=tokenizer,
        video_processor=SmolVLMVideoProcessor(),
        image_seq_len=1,
    ).save_pretrained(folder)
    return folder


def tiny_smolvla(dataset_root: Path, folder: Path) -> Path:
    """A SmolVLA checkpoint (about 0.2M parameters) reading both cameras and the state,
    saved with its processors; the VLM folder is ``folder/vlm`` (an absolute path in it)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDatasetMetadata
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.policies.smolvla.configuration_smolvla import SmolVLAConfig
    from lerobot.utils.feature_utils import dataset_to_policy_features

    vlm = tiny_smolvlm(folder / "vlm")
    meta = LeRobotDatasetMetadata("local/vtb", root=dataset_root)
    features = dataset_to_policy_features(meta.features)
    config = SmolVLAConfig(
        vlm_model_name=str(vlm.resolve()),
        load_vlm_weights=False,
        resize_imgs_with_padding=(32, 32),
        num_vlm_layers=2,
        num_steps=2,
        chunk_size=50,
        n_action_steps=50,
        device="cpu",
        push_to_hub=False,
    )
    config.input_features = {k: features[k] for k in (image_key("left"), image_key("wrist"), STATE)}
    config.output_features = {ACTION: features[ACTION]}
    torch.manual_seed(0)
    policy = make_policy(config, ds_meta=meta)
    pre, post = make_pre_post_processors(config, dataset_stats=meta.stats)
    out = folder / "checkpoint"
    for part in (policy, pre, post):
        part.save_pretrained(out)
    return out


def local_paligemma_tokenizer(cwd: Path) -> Path:
    """``cwd/google/paligemma-3b-pt-224``: transformers resolves a model name to a local folder
    of that relative path before the hub, so lerobot's factories find this one offline."""
    folder = cwd / PALIGEMMA_NAME
    word_tokenizer(["<pad>", "<unk>", "<bos>", "<eos>"]).save_pretrained(folder)
    return folder
