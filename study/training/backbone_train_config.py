"""The embedded backbone's training settings, apart from the training (torch, lerobot) so that
the command line reads its defaults without loading them."""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import ConfigError, require_positive, require_seed
from core.run.precision import Precision
from core.run.processes import require_processes
from study.training.backbones.local_vlm import VlmSize
from study.training.backbones.registry import BACKBONE_POLICIES, DEFAULT_POLICY


@dataclass(frozen=True)
class DiffusionSize:
    """The diffusion policy's U-Net and sampler (``--policy diffusion``)."""

    down_dims: tuple[int, ...] = (32, 64, 128)
    """Channels of the U-Net's levels; the horizon is the chunk rounded up to 2**levels."""
    kernel_size: int = 5
    groups: int = 8
    """Group norm groups; must divide every width."""
    step_embed_dim: int = 64
    """Width of the diffusion-step embedding."""
    train_timesteps: int = 100
    inference_steps: int = 10
    """DDIM steps per chunk at inference."""

    def __post_init__(self) -> None:
        if not self.down_dims or any(d <= 0 or d % self.groups for d in self.down_dims):
            raise ConfigError(
                f"diffusion down_dims {self.down_dims}: positive widths divisible by groups "
                f"{self.groups}"
            )
        for name in ("kernel_size", "groups", "step_embed_dim", "train_timesteps"):
            require_positive(name, getattr(self, name))
        if not 0 < self.inference_steps <= self.train_timesteps:
            raise ConfigError(
                f"diffusion inference_steps {self.inference_steps}: 1..{self.train_timesteps}"
            )


@dataclass(frozen=True)
class SmolVLASize:
    """SmolVLA's reduced VLM and its action expert (``--policy smolvla``)."""

    vlm: VlmSize = VlmSize()
    expert_width: float = 0.75
    """The action expert's width against the VLM's text width."""
    flow_steps: int = 10
    """Euler steps of the flow at inference."""

    def __post_init__(self) -> None:
        require_positive("expert_width", self.expert_width)
        require_positive("flow_steps", self.flow_steps)


@dataclass(frozen=True)
class BackboneTrainConfig:
    """Settings of one training of a backbone policy (``vtb train-backbone``)."""

    steps: int = 6000
    """About 8 minutes on this CPU at the default size (measured: 6,000 steps in 459 s, one
    thread, bfloat16)."""
    batch_size: int = 64
    lr: float = 1e-4
    chunk_size: int = 50
    dim_model: int = 128
    heads: int = 4
    feedforward: int = 512
    encoder_layers: int = 2
    seed: int = 0
    checkpoint_every: int = 1000
    """Steps between the checkpoints kept while training (marked unfinished until the last):
    a run killed outright resumes from the latest; SIGINT and SIGTERM save the steps done."""
    with_force: bool = False
    """The force-backbone baseline: the estimated wrench (6) and external joint torques (7)
    join the joint state in ``observation.state`` (21 dims)."""

    precision: str = Precision.BFLOAT16.value
    """The dtype the loss is computed in (``core.run.precision``); weights stay float32."""
    processes: int = 1
    """Processes computing each batch's gradient, one thread each (``core.run.data_parallel``):
    the same batch and steps; the draws inside the loss, and so the weights, differ with it."""
    policy: str = DEFAULT_POLICY
    """lerobot's policy type (``study.training.backbones.registry``); the ACT sizes above
    apply to ``act`` only."""
    diffusion: DiffusionSize = DiffusionSize()
    smolvla: SmolVLASize = SmolVLASize()
    init: str | None = None
    """A pretrained checkpoint of the same policy type to start from (``--init``); its sizes
    and its VLM then replace those above."""
    peft: bool = False
    """Fine-tune ``init`` through LoRA adapters alone, lerobot's ``use_peft`` path (``--peft``)."""
    lora_rank: int = 16
    """LoRA's rank (lerobot's ``PeftConfig.r`` default)."""

    def __post_init__(self) -> None:
        BACKBONE_POLICIES.require(self.policy)
        Precision.parse(self.precision)
        require_processes(self.processes)
        require_positive("--steps", self.steps)
        require_positive("--batch-size", self.batch_size)
        require_positive("lr", self.lr)
        for name in ("chunk_size", "dim_model", "heads", "feedforward", "encoder_layers"):
            require_positive(name, getattr(self, name))
        require_positive("checkpoint_every", self.checkpoint_every)
        require_seed("--seed", self.seed)
        require_positive("--lora-rank", self.lora_rank)
        if self.peft and self.init is None:
            raise ConfigError(
                "--peft fine-tunes a pretrained checkpoint through LoRA: give --init "
                "PRETRAINED_DIR (a LoRA from scratch would train only the adapters of "
                "random weights)"
            )


def config_from_stored(stored: dict) -> BackboneTrainConfig:
    """The configuration a checkpoint stored (``asdict``), nested sizes rebuilt; a run stored
    before a field existed gets its default, which is what it ran with."""
    values = dict(stored)
    if isinstance(values.get("diffusion"), dict):
        size = dict(values["diffusion"])
        size["down_dims"] = tuple(size.get("down_dims", DiffusionSize.down_dims))
        values["diffusion"] = DiffusionSize(**size)
    if isinstance(values.get("smolvla"), dict):
        size = dict(values["smolvla"])
        size["vlm"] = VlmSize(**size.get("vlm", {}))
        values["smolvla"] = SmolVLASize(**size)
    return BackboneTrainConfig(**values)
