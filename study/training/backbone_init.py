"""A backbone that starts from a pretrained checkpoint (``vtb train-backbone --init``), all of
it trained or, with ``--peft``, LoRA adapters alone, through lerobot's own mechanism.

As ``lerobot-train`` does with ``--policy.pretrained_path`` and ``--peft``: the policy comes
from ``make_policy`` with ``pretrained_path`` set (``from_pretrained``), ``--peft`` wraps it
with ``PreTrainedPolicy.wrap_with_peft`` (the policy's default LoRA targets, for SmolVLA the
action expert's q/v projections and the state and action projections; every base weight
frozen), and the processors are the checkpoint's with the new export's statistics. The
checkpoint's own VLM folder (its tokenizer's vocabulary) is kept, not rebuilt. A LoRA
fine-tune is saved in lerobot's PEFT layout (``adapter_config.json``,
``adapter_model.safetensors``, ``config.json`` with ``use_peft``) with the pretrained weights
copied into ``base/``, so that the checkpoint stands alone wherever it is moved;
``dataset.backbones.lerobot_policy`` loads it from there.
"""

from __future__ import annotations

import json
import logging
import shutil
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING

from core.errors import ConfigError, InputFileError
from dataset.backbones.checkpoint_files import PEFT_BASE, SUMMARY, VLM_FOLDER

if TYPE_CHECKING:
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.configs.types import PolicyFeature

    from study.training.backbone_train_config import BackboneTrainConfig

WEIGHTS = "model.safetensors"


def require_init(init: str | Path, policy: str) -> Path:
    """``init`` as a checkpoint to start a ``policy`` from, or one error naming both; reads
    JSON only (no torch), so commands check it before any long work."""
    path = Path(init)
    config = path / "config.json"
    if not config.is_file():
        raise InputFileError(path, "--init: not a lerobot policy checkpoint (no config.json)")
    try:
        data = json.loads(config.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(config, f"unreadable ({exc})") from None
    stored = data.get("type") if isinstance(data, dict) else None
    if not isinstance(stored, str):
        raise InputFileError(config, "--init: not a lerobot policy configuration (no type)")
    if stored != policy:
        raise ConfigError(f"--init {path} is a {stored} policy, not --policy {policy}")
    if data.get("use_peft"):
        raise ConfigError(
            f"--init {path} is a LoRA fine-tune; give the checkpoint it was fine-tuned from"
        )
    if not (path / WEIGHTS).is_file():
        raise InputFileError(path, f"--init: no {WEIGHTS} beside its config.json")
    summary = _summary(path)
    if summary.get("finished") is False:
        raise ConfigError(
            f"--init {path}: unfinished ({summary.get('steps')} of "
            f"{summary.get('steps_planned')} steps); continue it with --resume first"
        )
    return path


def require_fit(
    init: Path,
    config: PreTrainedConfig,
    features: dict[str, PolicyFeature],
    state_names: tuple[str, ...],
    root: Path,
) -> None:
    """The checkpoint's features are the export's (cameras: present; any other feature: the
    same shape; the joint state: the same names), or one error naming both."""
    from lerobot.configs.types import FeatureType

    for key, feature in {**config.input_features, **config.output_features}.items():
        have = features.get(key)
        if have is None:
            raise ConfigError(f"--init {init} reads {key}, which {root} does not have")
        if feature.type is not FeatureType.VISUAL and tuple(have.shape) != tuple(feature.shape):
            raise ConfigError(
                f"--init {init} has {key} of shape {tuple(feature.shape)} but {root} has "
                f"{tuple(have.shape)}"
            )
    trained = _summary(init).get("state_names")
    if trained is not None and tuple(trained) != tuple(state_names):
        raise ConfigError(
            f"--init {init} reads observation.state as {len(trained)} values ({trained[-1]} "
            f"last) but {root} gives {len(state_names)} ({state_names[-1]} last)"
        )


def init_config(init: Path, support: Path) -> PreTrainedConfig:
    """The checkpoint's lerobot configuration, its VLM folder copied into ``support`` and
    pointed at there; ``pretrained_path`` set, as lerobot's fine-tuning sets it."""
    from lerobot.configs.policies import PreTrainedConfig

    try:
        config = PreTrainedConfig.from_pretrained(init)
    except (OSError, ValueError, KeyError) as exc:
        raise InputFileError(init, f"cannot read the policy configuration ({exc})") from None
    config.device = "cpu"
    config.pretrained_path = init.resolve()
    if (init / VLM_FOLDER).is_dir():
        shutil.copytree(init / VLM_FOLDER, support / VLM_FOLDER)
        config.vlm_model_name = str(support / VLM_FOLDER)
    return config


def load_init(
    init: Path,
    cfg: BackboneTrainConfig,
    config: PreTrainedConfig,
    stats: dict,
    support: Path,
    ds_meta,
):
    """(policy, preprocessor, postprocessor) started from ``init``: the whole policy, or its
    LoRA-wrapped form with ``cfg.peft`` (the pretrained weights then copied into
    ``support/base``)."""
    from lerobot.configs.default import PeftConfig
    from lerobot.policies.factory import make_policy, make_pre_post_processors

    policy = make_policy(config, ds_meta=ds_meta)
    if cfg.peft:
        root = logging.getLogger()
        root.addFilter(_not_from_scratch)
        try:
            lora = asdict(PeftConfig(r=cfg.lora_rank))
            policy = policy.wrap_with_peft(peft_cli_overrides=lora)
        except ValueError as exc:  # a policy type without LoRA targets (ACT, diffusion)
            raise ConfigError(f"--peft on a {config.type} policy: {exc}") from None
        finally:
            root.removeFilter(_not_from_scratch)
        (support / PEFT_BASE).mkdir()
        shutil.copy2(init / "config.json", support / PEFT_BASE / "config.json")
        shutil.copy2(init / WEIGHTS, support / PEFT_BASE / WEIGHTS)
    features = {**config.input_features, **config.output_features}
    pre_overrides: dict = {
        "device_processor": {"device": "cpu"},
        "normalizer_processor": {
            "features": features,
            "norm_map": config.normalization_mapping,
            "stats": stats,
        },
    }
    if (support / VLM_FOLDER).is_dir():
        pre_overrides["tokenizer_processor"] = {"tokenizer_name": config.vlm_model_name}
    pre, post = make_pre_post_processors(
        config,
        pretrained_path=str(init),
        preprocessor_overrides=pre_overrides,
        postprocessor_overrides={
            "unnormalizer_processor": {
                "features": config.output_features,
                "norm_map": config.normalization_mapping,
                "stats": stats,
            }
        },
    )
    return policy, pre, post


def _not_from_scratch(record: logging.LogRecord) -> bool:
    """SmolVLA warns of PEFT "from scratch" whenever its VLM was not loaded from the hub
    (``load_vlm_weights``); here the VLM's weights come from the pretrained checkpoint."""
    return "from scratch using PEFT" not in record.getMessage()


def _summary(path: Path) -> dict:
    summary = path / SUMMARY
    if not summary.is_file():
        return {}
    try:
        data = json.loads(summary.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(summary, f"unreadable ({exc})") from None
    return data if isinstance(data, dict) else {}
