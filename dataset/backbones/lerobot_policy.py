"""Any lerobot policy checkpoint directory as a backbone, with its saved processors.

Loads the config, weights and the pre/post-processor pipelines saved beside them
(``save_pretrained`` of the policy and of both pipelines), and calls
``predict_action_chunk``: the chunk comes back unnormalised, in the dataset's action space.
A policy that reads a window of observations (lerobot's ``observation_delta_indices``, as
the diffusion policy's ``n_obs_steps``) is given the current one repeated, as lerobot's own
``select_action`` fills its queue at the first step. The layout of ``observation.state``
comes from ``vtb_backbone.json`` (written by ``vtb train-backbone``) when present, else from
its size (``dataset.force_state``). A LoRA fine-tune (lerobot's PEFT layout, ``use_peft`` in
its config) is its pretrained weights from ``base/`` with the adapter read by peft, merged into
them for inference (the same chunks, one matrix product a layer).
"""

from __future__ import annotations

import hashlib
import inspect
import json
from pathlib import Path

import numpy as np
import torch

from core.errors import ConfigError, InputFileError
from dataset.backbone import Backbone, Observation
from dataset.backbones.checkpoint_files import PEFT_BASE, SUMMARY, VLM_FOLDER
from dataset.features import STATE
from dataset.force_state import PLAIN_STATE_NAMES, state_layout

__all__ = ["PEFT_BASE", "SUMMARY", "VLM_FOLDER", "LeRobotBackbone"]


class LeRobotBackbone(Backbone):
    def __init__(self, path: str | Path, device: str = "cpu") -> None:
        self.path = Path(path)
        if not (self.path / "config.json").is_file():  # before lerobot loads (seconds)
            raise InputFileError(self.path, "not a lerobot policy checkpoint (no config.json)")
        from lerobot.configs.policies import PreTrainedConfig
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors

        try:
            config = PreTrainedConfig.from_pretrained(self.path)
            config.device = device
            overrides = {}
            if (self.path / VLM_FOLDER).is_dir():
                config.vlm_model_name = str((self.path / VLM_FOLDER).resolve())
                overrides = {"tokenizer_processor": {"tokenizer_name": config.vlm_model_name}}
            self.policy = _load_policy(get_policy_class(config.type), self.path, config)
            self.pre, self.post = make_pre_post_processors(
                config, pretrained_path=str(self.path), preprocessor_overrides=overrides
            )
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
            raise InputFileError(self.path, f"cannot load the policy ({exc})") from None
        self.policy.eval()
        self.config = config
        self.device = device
        self.horizon = int(getattr(config, "chunk_size", getattr(config, "n_action_steps", 1)))
        self._inputs = frozenset(config.input_features)
        # A sampling policy (diffusion, flow matching) takes its noise as an argument.
        self._samples = "noise" in inspect.signature(self.policy.predict_action_chunk).parameters
        offsets = getattr(config, "observation_delta_indices", None)
        self._history = None if offsets is None else len(offsets)
        self._check_type(config.type)
        self._state_names = PLAIN_STATE_NAMES
        if STATE in config.input_features:
            summary = self.path / SUMMARY
            names = None
            if summary.is_file():
                names = json.loads(summary.read_text()).get("state_names")
            size = int(config.input_features[STATE].shape[0])
            try:
                self._state_names = state_layout(names, size)
            except ConfigError as exc:
                raise InputFileError(self.path, str(exc)) from None

    def _check_type(self, stored: str) -> None:
        """The checkpoint's lerobot type against the one ``vtb train-backbone`` wrote."""
        summary = self.path / SUMMARY
        if not summary.is_file():
            return
        trained = json.loads(summary.read_text()).get("policy", "act")
        if trained != stored:
            raise InputFileError(
                self.path, f"config.json is a {stored} policy but {SUMMARY} says {trained}"
            )

    @property
    def id(self) -> str:
        return f"lerobot:{self.path.resolve()}"

    @property
    def input_keys(self) -> frozenset[str]:
        return self._inputs

    @property
    def state_names(self) -> tuple[str, ...]:
        return self._state_names

    def predict_chunk(self, observation: Observation) -> np.ndarray:
        return self._predict([observation])[0]

    def predict_chunks(self, observations: list[Observation]) -> np.ndarray:
        """The chunks in batches of :data:`BATCH` (the residual builder's cost). A
        deterministic policy's equal ``predict_chunk``'s to float32 rounding (a batch is
        summed in another order: 4.8e-7 at most over an ACT's episode of 359 chunks, 4.8x
        faster); a sampling policy's noise is seeded from its batch."""
        parts = [
            self._predict(observations[i : i + BATCH]) for i in range(0, len(observations), BATCH)
        ]
        return np.concatenate(parts) if parts else np.zeros((0, self.horizon, 0))

    @torch.inference_mode()
    def _predict(self, observations: list[Observation]) -> np.ndarray:
        batch: dict[str, object] = {}
        for key in self._inputs:
            value = torch.as_tensor(
                np.stack([np.asarray(o[key]) for o in observations]), dtype=torch.float32
            )
            if self._history is not None:  # a policy of observation windows: the current one
                value = value.unsqueeze(1).expand(
                    len(observations), self._history, *value.shape[1:]
                )
            batch[key] = value
        batch["task"] = [str(o.get("task", "")) for o in observations]
        batch = self.pre(batch)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(_noise_seed(batch, self._inputs))
            chunk = self.policy.predict_action_chunk(batch)  # (B, H, dim), normalised
        chunk = self.post(chunk)
        return chunk.detach().cpu().numpy().astype(float)


def _load_policy(cls, path: Path, config):
    """The policy's weights, or its pretrained ones from ``base/`` with its LoRA adapter."""
    if not getattr(config, "use_peft", False):
        return cls.from_pretrained(path, config=config)
    from peft import PeftModel

    if not (path / PEFT_BASE / "model.safetensors").is_file():
        raise InputFileError(path, f"a LoRA fine-tune without {PEFT_BASE}/ (its base weights)")
    base = cls.from_pretrained(path / PEFT_BASE, config=config)
    return PeftModel.from_pretrained(base, path).merge_and_unload()


BATCH = 64
"""Observations per call in ``predict_chunks``."""


def _noise_seed(batch: dict, keys: frozenset[str]) -> int:
    """A seed from the observations themselves: a sampling policy gives one chunk for one
    observation (and one batch), whatever ran before it, so a seed still fixes an episode."""
    digest = hashlib.blake2b(digest_size=8)
    for key in sorted(keys):
        digest.update(batch[key].detach().cpu().numpy().tobytes())
    return int.from_bytes(digest.digest(), "little") & (2**63 - 1)
