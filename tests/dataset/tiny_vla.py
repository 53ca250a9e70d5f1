"""A PaliGemma-style tokenizer built offline, for pi0's and pi0.5's processors.

pi0 and pi0.5 have no size knob (see ``test_vla_backbones``); what can be built of them here
is their processors, with a word-level tokenizer over the tasks' instructions
(``study.training.backbones.local_vlm``, which SmolVLA's local VLM uses too).
"""

from __future__ import annotations

from pathlib import Path

from study.training.backbones.local_vlm import word_tokenizer
from teleop.tasks.registry import TASKS

PALIGEMMA_NAME = "google/paligemma-3b-pt-224"
"""The tokenizer lerobot's pi0 and pi0.5 processor factories name (fixed in their code)."""


def local_paligemma_tokenizer(cwd: Path) -> Path:
    """``cwd/google/paligemma-3b-pt-224``: transformers resolves a model name to a local folder
    of that relative path before the hub, so lerobot's factories find this one offline."""
    folder = cwd / PALIGEMMA_NAME
    word_tokenizer([TASKS.create(n).instruction for n in TASKS.names()]).save_pretrained(folder)
    return folder
