"""A SmolVLM built from a local configuration: the architecture, no pretrained weights.

lerobot's SmolVLA reads its vision-language model's architecture and processor from
``vlm_model_name``, which may be a folder: here one written offline, a SmolVLM configuration
at reduced size and a processor whose tokenizer is a word-level one over the registered
tasks' instructions (the pretrained tokenizer and weights live on the hub, which this machine
cannot reach). The folder travels inside the checkpoint as ``vlm/``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from core.errors import ConfigError, require_positive
from dataset.backbones.checkpoint_files import VLM_FOLDER

__all__ = ["VLM_FOLDER", "VlmSize", "word_tokenizer", "write_local_vlm"]


SMOLVLM_TOKENS = {
    "image_token": "<image>",
    "fake_image_token": "<fake_token_around_image>",
    "global_image_token": "<global-img>",
    "end_of_utterance_token": "<end_of_utterance>",
}
"""The special tokens SmolVLM's processor looks up on its tokenizer."""
BASIC_TOKENS = ["<pad>", "<unk>", "<bos>", "<eos>", "<|im_start|>"]


@dataclass(frozen=True)
class VlmSize:
    """The reduced SmolVLM: a ViT over ``image`` px frames and a small llama text model."""

    image: int = 32
    """px, square; SmolVLA pads each camera's frame to it. 64 px trains at 1.05 steps/s on
    one thread here against 5.0 at 32 px (batch 64; ``docs/backbones.md``)."""
    patch: int = 8
    vision_width: int = 64
    vision_layers: int = 2
    text_width: int = 128
    text_layers: int = 4
    heads: int = 4
    kv_heads: int = 2
    pixel_shuffle: int = 2
    """SmolVLM's scale factor: (image / patch / pixel_shuffle)**2 tokens per frame."""

    def __post_init__(self) -> None:
        for name in ("image", "patch", "vision_width", "vision_layers", "text_width"):
            require_positive(name, getattr(self, name))
        for name in ("text_layers", "heads", "kv_heads", "pixel_shuffle"):
            require_positive(name, getattr(self, name))
        side = self.image // self.patch
        if self.image % self.patch or side % self.pixel_shuffle:
            raise ConfigError(
                f"smolvla image {self.image} px: a multiple of patch {self.patch} whose "
                f"patch count per side is a multiple of pixel_shuffle {self.pixel_shuffle}"
            )
        if self.text_width % self.heads or self.heads % self.kv_heads:
            raise ConfigError(
                f"smolvla text width {self.text_width}, heads {self.heads}, kv heads "
                f"{self.kv_heads}: the width divides into heads, the heads into kv heads"
            )

    @property
    def tokens_per_image(self) -> int:
        return (self.image // self.patch // self.pixel_shuffle) ** 2


def word_tokenizer(instructions: list[str]):
    """A lower-casing word-level fast tokenizer over ``instructions``' words."""
    from tokenizers import Tokenizer, models, normalizers, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    words = sorted({w for text in instructions for w in text.lower().split()})
    specials = [*BASIC_TOKENS, *SMOLVLM_TOKENS.values()]
    vocab = {t: i for i, t in enumerate([*specials, *words])}
    tok = Tokenizer(models.WordLevel(vocab, unk_token="<unk>"))
    tok.normalizer = normalizers.Lowercase()
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    return PreTrainedTokenizerFast(
        tokenizer_object=tok,
        pad_token="<pad>",
        unk_token="<unk>",
        bos_token="<bos>",
        eos_token="<eos>",
        extra_special_tokens=SMOLVLM_TOKENS,
    )


def write_local_vlm(folder: Path, size: VlmSize, instructions: list[str]) -> Path:
    """``folder``: config.json, the processor and the tokenizer of a SmolVLM (no weights)."""
    from transformers import SmolVLMConfig, SmolVLMProcessor
    from transformers.models.smolvlm.image_processing_smolvlm import SmolVLMImageProcessor
    from transformers.models.smolvlm.video_processing_smolvlm import SmolVLMVideoProcessor

    tokenizer = word_tokenizer(instructions)
    config = SmolVLMConfig(
        vision_config=dict(
            hidden_size=size.vision_width,
            intermediate_size=2 * size.vision_width,
            num_hidden_layers=size.vision_layers,
            num_attention_heads=size.heads,
            image_size=size.image,
            patch_size=size.patch,
        ),
        text_config=dict(
            model_type="llama",
            hidden_size=size.text_width,
            intermediate_size=2 * size.text_width,
            num_hidden_layers=size.text_layers,
            num_attention_heads=size.heads,
            num_key_value_heads=size.kv_heads,
            head_dim=size.text_width // size.heads,
            vocab_size=len(tokenizer),
            max_position_embeddings=512,
        ),
        scale_factor=size.pixel_shuffle,
        image_token_id=tokenizer.convert_tokens_to_ids("<image>"),
    )
    config.save_pretrained(folder)
    SmolVLMProcessor(
        image_processor=SmolVLMImageProcessor(),
        tokenizer=tokenizer,
        video_processor=SmolVLMVideoProcessor(),
        image_seq_len=size.tokens_per_image,
    ).save_pretrained(folder)
    return folder
