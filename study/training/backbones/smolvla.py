"""lerobot's SmolVLA: a flow-matching action expert on a vision-language model, trained here
from scratch at reduced size.

It reads both cameras, the joint state and the task's instruction, as the VLAs of the paper
do (not the visible scene state: a VLA sees the scene through its cameras). The VLM is the
SmolVLM architecture built from a local configuration (``local_vlm``), with no pretrained
weights: the hub is out of reach here and a 500M-parameter VLM cannot be trained on two CPU
cores. So this is the architecture without its pretraining, and the whole model trains (the
VLM is not frozen, unlike fine-tuning a pretrained SmolVLA). Camera frames are decoded once
(``frames``) at the VLM's image size.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dataset.features import CAMERAS, STATE, image_key
from study.training.backbones.frames import decode_camera
from study.training.backbones.local_vlm import VLM_FOLDER, write_local_vlm
from study.training.backbones.policy import BackbonePolicy
from study.training.backbones.samples import ChunkSamples

if TYPE_CHECKING:
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.configs.types import PolicyFeature

    from study.training.backbone_train_config import BackboneTrainConfig


class SmolVLAPolicy(BackbonePolicy):
    name = "smolvla"
    about = "lerobot SmolVLA from scratch: a reduced SmolVLM (32 px frames) and flow matching"
    default_steps = 6000
    language = True

    def inputs(self, features: dict[str, PolicyFeature]) -> tuple[str, ...]:
        return (*(image_key(c) for c in CAMERAS), STATE)

    def config(
        self, cfg: BackboneTrainConfig, features: dict[str, PolicyFeature], support: Path
    ) -> PreTrainedConfig:
        from lerobot.policies.smolvla.configuration_smolvla import SmolVLAConfig

        from teleop.tasks.registry import TASKS

        size = cfg.smolvla
        instructions = [TASKS.create(n).instruction for n in TASKS.names()]
        vlm = write_local_vlm(support / VLM_FOLDER, size.vlm, instructions)
        config = SmolVLAConfig(
            vlm_model_name=str(vlm),
            load_vlm_weights=False,
            train_expert_only=False,
            freeze_vision_encoder=False,
            resize_imgs_with_padding=(size.vlm.image, size.vlm.image),
            num_vlm_layers=size.vlm.text_layers,
            expert_width_multiplier=size.expert_width,
            num_steps=size.flow_steps,
            chunk_size=cfg.chunk_size,
            n_action_steps=cfg.chunk_size,
            device="cpu",
            push_to_hub=False,
            optimizer_lr=cfg.lr,
        )
        config.input_features = {k: features[k] for k in self.inputs(features)}
        return config

    def samples(
        self, ds, config: PreTrainedConfig, with_force: bool, log: Callable[[str], None]
    ) -> ChunkSamples:
        side = config.resize_imgs_with_padding[0]
        cameras = [k for k in config.input_features if k.startswith("observation.images.")]
        frames = {key: decode_camera(ds, key, side, log) for key in cameras}
        rows = ds.hf_dataset.with_format("numpy")
        table = ds.meta.tasks
        names = {int(i): str(t) for t, i in zip(table.index, table.task_index, strict=True)}
        tasks = [names[int(i)] for i in np.asarray(rows["task_index"])]
        return ChunkSamples(
            ds,
            list(config.input_features),
            config.action_delta_indices,
            config.observation_delta_indices,
            with_force=with_force,
            frames=frames,
            tasks=tasks,
        )
