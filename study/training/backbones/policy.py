"""What a backbone policy is: lerobot's configuration of one policy type, sized for this CPU.

Every policy trains through the one loop of ``study.training.train_backbone`` and is read back
by ``dataset.backbones.lerobot_policy`` from its lerobot checkpoint; a policy only says how its
lerobot configuration is built and which dataset features it reads.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from dataset.features import ENV_STATE, STATE
from study.training.backbones.samples import ChunkSamples

if TYPE_CHECKING:
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.configs.types import PolicyFeature

    from study.training.backbone_train_config import BackboneTrainConfig


class BackbonePolicy(ABC):
    """A registered backbone policy type (``act``, ``diffusion``, ...)."""

    name: ClassVar[str]
    """Its ``--policy`` name, which is also lerobot's policy type."""
    about: ClassVar[str]
    """One line for ``--help``: the architecture and its size here."""
    default_steps: ClassVar[int]
    """Training steps when ``--steps`` is not given."""
    language: ClassVar[bool] = False
    """It reads the task's instruction, so one policy can learn several tasks
    (``vtb pretrain-backbone`` takes only such a policy)."""

    def inputs(self, features: dict[str, PolicyFeature]) -> tuple[str, ...]:
        """The dataset features the policy reads (``features``: the dataset's, as lerobot
        types them). The joint state and the visible scene state: never forces, hidden
        parameters or, unless a policy needs them, images."""
        return (STATE, ENV_STATE)

    @abstractmethod
    def config(
        self, cfg: BackboneTrainConfig, features: dict[str, PolicyFeature], support: Path
    ) -> PreTrainedConfig:
        """lerobot's configuration for one training, its ``input_features`` set to
        ``inputs(features)`` (action chunk: ``cfg.chunk_size`` steps). Files the policy needs
        beside its weights (a local VLM) go into the folder ``support``, which the checkpoint
        keeps."""

    def samples(
        self, ds, config: PreTrainedConfig, with_force: bool, log: Callable[[str], None]
    ) -> ChunkSamples:
        """The training samples: the non-image inputs from the parquet columns."""
        return ChunkSamples(
            ds,
            list(config.input_features),
            config.action_delta_indices,
            config.observation_delta_indices,
            with_force=with_force,
        )
