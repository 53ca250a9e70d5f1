"""Any lerobot policy checkpoint directory as a backbone, with its saved processors.

Loads the config, weights and the pre/post-processor pipelines saved beside them
(``save_pretrained`` of the policy and of both pipelines), and calls
``predict_action_chunk``: the chunk comes back unnormalised, in the dataset's action space.
The layout of ``observation.state`` comes from ``vtb_backbone.json`` (written by ``vtb
train-backbone``) when present, else from its size (``dataset.force_state``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from core.errors import ConfigError, InputFileError
from dataset.backbone import Backbone, Observation
from dataset.features import STATE
from dataset.force_state import PLAIN_STATE_NAMES, state_layout

SUMMARY = "vtb_backbone.json"
"""Written beside the weights by ``vtb train-backbone``: inputs, state names, training."""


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
            self.policy = get_policy_class(config.type).from_pretrained(self.path, config=config)
            self.pre, self.post = make_pre_post_processors(config, pretrained_path=str(self.path))
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
            raise InputFileError(self.path, f"cannot load the policy ({exc})") from None
        self.policy.eval()
        self.config = config
        self.device = device
        self.horizon = int(getattr(config, "chunk_size", getattr(config, "n_action_steps", 1)))
        self._inputs = frozenset(config.input_features)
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

    @property
    def id(self) -> str:
        return f"lerobot:{self.path.resolve()}"

    @property
    def input_keys(self) -> frozenset[str]:
        return self._inputs

    @property
    def state_names(self) -> tuple[str, ...]:
        return self._state_names

    @torch.inference_mode()
    def predict_chunk(self, observation: Observation) -> np.ndarray:
        batch: dict[str, object] = {}
        for key in self._inputs:
            batch[key] = torch.as_tensor(np.asarray(observation[key]), dtype=torch.float32)[None]
        batch["task"] = [str(observation.get("task", ""))]
        batch = self.pre(batch)
        chunk = self.policy.predict_action_chunk(batch)  # (1, H, dim), normalised
        chunk = self.post(chunk)
        return chunk[0].detach().cpu().numpy().astype(float)
