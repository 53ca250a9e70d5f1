"""PRIVILEGED bound: the residual adapter given each trial's hidden contact parameters."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from dataset.residuals.choices import Target
from study.methods.entry import Method, StudyRun, TrainJob, TrialContext
from study.methods.names import MethodName

if TYPE_CHECKING:
    from teleop.command_source import CommandSource


def _build(ctx: TrialContext) -> CommandSource:
    from study.methods.privileged_policy import PrivilegedPolicy

    return PrivilegedPolicy(ctx.backbone, ctx.model, **ctx.policy_kwargs())


def _load(run: str) -> Any:
    from study.training.privileged_adapter import load_privileged_adapter

    return load_privileged_adapter(run)


def _train(job: TrainJob) -> None:
    from adapter.train_config import TrainConfig
    from core.run.run_folder import checkpoint_step
    from study.training.train_privileged import train_privileged_adapter

    if checkpoint_step(job.run) >= job.adapter_steps:
        return
    assert job.residuals is not None
    job.log(f"[{job.task}] training the PRIVILEGED adapter ({job.adapter_steps} steps)")
    train_privileged_adapter(
        job.residuals,
        job.run,
        TrainConfig(steps=job.adapter_steps),
        resume=(job.run / "config.json").exists(),
        progress=False,
    )


PRIVILEGED = Method(
    MethodName.PRIVILEGED,
    _build,
    "--privileged-adapter",
    _load,
    space_from_run=True,
    study_run=StudyRun("adapter_privileged", _train, Target.DESIRED),
    reads_hidden=True,
)
