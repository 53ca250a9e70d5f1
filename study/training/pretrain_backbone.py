"""One language-conditioned policy trained on several tasks' exports at once: the pretrained
generalist that ``vtb train-backbone --init`` fine-tunes per task (``vtb pretrain-backbone``).

The instruction names the task (each export's episodes carry their task string); what a
multi-task policy sees of exports whose scene states differ is in
``study.training.backbones.exports``. A policy that does not read the instruction is refused:
it could not tell the tasks apart where their joint states and cameras look alike.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from pathlib import Path

from core.errors import ConfigError
from study.training.backbone_train_config import BackboneTrainConfig
from study.training.backbones.registry import BACKBONE_POLICIES

PRETRAIN_STEPS = 30000
"""1.7 hours at the 5.0 steps/s recorded for SmolVLA's default size on one thread, 7-9 hours
at the 0.9-1.2 measured beside a running study (``docs/pretraining.md``)."""


def language_policies() -> list[str]:
    """The registered policies that read the task's instruction."""
    return [n for n in BACKBONE_POLICIES.names() if BACKBONE_POLICIES.create(n).language]


def require_language_policy(policy: str) -> None:
    """A ConfigError, listing the allowed names, unless ``policy`` reads the instruction."""
    BACKBONE_POLICIES.require(policy)
    allowed = language_policies()
    if policy not in allowed:
        raise ConfigError(
            f"--policy {policy} does not read the task's instruction, so one policy of it "
            f"cannot learn several tasks; pretrain one of: {', '.join(allowed)}"
        )


def pretrain_backbone(
    roots: Sequence[str | Path],
    out: str | Path,
    cfg: BackboneTrainConfig,
    *,
    repo_id: str = "local/vtb",
    progress: bool = True,
    resume: bool = False,
    log: Callable[[str], None] = print,
    given: Collection[str] | None = None,
) -> dict:
    """Train ``cfg.policy`` from scratch on every export in ``roots``; returns the summary."""
    require_language_policy(cfg.policy)
    if cfg.init is not None or cfg.with_force:
        raise ConfigError(
            "pretraining starts from scratch on the joint state: no --init, no --with-force"
        )
    if not roots:
        raise ConfigError("give at least one export")
    from study.training.train_backbone import train_on_exports

    return train_on_exports(
        roots, out, cfg, repo_id=repo_id, progress=progress, resume=resume, log=log, given=given
    )
