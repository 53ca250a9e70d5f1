"""A backbone training's checkpoint on disk: lerobot's policy folder (the policy, its pre-
and post-processors, the support files such as the VLM), ``vtb_backbone.json`` and
``training_state/``, written whole or not at all, and read back for ``--resume``."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Protocol

import torch

from adapter.checkpoint import load_weights, save_optimizer
from core.errors import InputFileError
from core.partial import partial_path
from core.run.atomic_file import write_failure
from core.run.random_state import RandomState
from dataset.backbones.lerobot_policy import SUMMARY

TRAIN_STATE = "training_state"
"""Folder in the checkpoint: optimiser state and step, for ``--resume``."""


class SavedModel(Protocol):
    policy: torch.nn.Module
    pre: object
    post: object
    support: Path


def load_trained(policy: torch.nn.Module, out: Path, peft: bool) -> None:
    """The weights trained so far: the whole policy's, or a LoRA fine-tune's adapters."""
    if not peft:
        load_weights(policy, out)
        return
    from peft import set_peft_model_state_dict
    from safetensors.torch import load_file

    path = out / "adapter_model.safetensors"
    try:
        set_peft_model_state_dict(policy, load_file(path))
    except (OSError, RuntimeError) as exc:
        raise InputFileError(path, f"cannot load the adapter ({exc})") from None


def save_checkpoint(
    out: Path,
    model: SavedModel,
    optimizer: torch.optim.Optimizer,
    summary: dict,
    random: RandomState,
) -> None:
    """The lerobot checkpoint with its support files, the summary and the training state
    (with the loop's ``random`` streams), built beside ``out`` and moved into place whole
    (replacing an unfinished one)."""
    tmp = partial_path(out)
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        shutil.copytree(model.support, tmp)
        model.policy.save_pretrained(tmp)
        if getattr(model.policy.config, "use_peft", False):
            model.policy.config.save_pretrained(tmp)  # peft writes the adapter's alone
        model.pre.save_pretrained(tmp)
        model.post.save_pretrained(tmp)
        (tmp / TRAIN_STATE).mkdir()
        save_optimizer(tmp / TRAIN_STATE, optimizer, {"step": summary["steps"], **summary}, random)
        (tmp / SUMMARY).write_text(json.dumps(summary, indent=1))
    except BaseException as exc:  # an interrupt or a full disk: nothing half-written stays
        shutil.rmtree(tmp, ignore_errors=True)
        failure = write_failure(out, exc)
        if failure is not None:
            raise failure from None
        raise
    old = out.with_name(out.name + ".old")
    if out.exists():
        shutil.rmtree(old, ignore_errors=True)
        out.rename(old)
    tmp.rename(out)
    shutil.rmtree(old, ignore_errors=True)
