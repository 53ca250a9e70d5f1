"""The backbone alone, and the force backbone (the tactile baseline: wrench and external torques
in its state): the slow-fast policy without an adapter."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from core.errors import ConfigError
from study.methods.entry import Method, StudyRun, TrainJob, TrialContext
from study.methods.names import MethodName

if TYPE_CHECKING:
    from teleop.command_source import CommandSource

FORCE_FOLDER = "backbone_force"


def build_backbone_alone(ctx: TrialContext) -> CommandSource:
    """The backbone's chunks played as they come (no residual)."""
    from adapter.policy import SlowFastPolicy

    return SlowFastPolicy(ctx.backbone, None, **ctx.policy_kwargs())


def train_backbone_run(job: TrainJob, *, with_force: bool = False) -> None:
    """Train (or continue) a backbone on the task's export unless it has ``backbone_steps``."""
    from dataset.torch_threads import training_processes
    from study.training.backbone_train_config import BackboneTrainConfig
    from study.training.train_backbone import read_summary, train_backbone, trained_steps

    summary = read_summary(job.run) if job.run.exists() else None
    if summary is not None and summary.get("policy", "act") != job.policy:
        raise ConfigError(
            f"{job.run}: a {summary.get('policy', 'act')} backbone, not {job.policy}; "
            "give another --out for another policy"
        )
    # The force backbone's state (21 values) is not a pretrained checkpoint's: from scratch.
    init = None if with_force else job.init
    if summary is not None and summary.get("init") != _resolved(init):
        raise ConfigError(
            f"{job.run}: a backbone started from {summary.get('init') or 'scratch'}, not "
            f"{_resolved(init) or 'scratch'}; give another --out"
        )
    if trained_steps(job.run) >= job.backbone_steps:
        return
    what = "the force backbone" if with_force else "the backbone"
    how = "" if init is None else f", from {init}{' through LoRA' if job.peft else ''}"
    job.log(f"[{job.task}] training {what} ({job.policy}, {job.backbone_steps} steps{how})")
    train_backbone(
        job.lerobot,
        job.run,
        BackboneTrainConfig(
            steps=job.backbone_steps,
            with_force=with_force,
            policy=job.policy,
            init=init,
            peft=job.peft and init is not None,
            processes=training_processes(),
        ),
        repo_id=f"local/{job.task}",
        progress=False,
        resume=job.run.exists(),
        log=job.log,
    )


def _resolved(init: str | None) -> str | None:
    return None if init is None else str(Path(init).resolve())


def _train_force_backbone(job: TrainJob) -> None:
    train_backbone_run(job, with_force=True)


BACKBONE = Method(MethodName.BACKBONE, build_backbone_alone)
FORCE_BACKBONE = Method(
    MethodName.FORCE_BACKBONE,
    build_backbone_alone,
    study_run=StudyRun(FORCE_FOLDER, _train_force_backbone),
    backbone=FORCE_FOLDER,
)
