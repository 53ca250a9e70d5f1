"""The VLA-Touch-style baseline: every backbone chunk refined once by the chunk refiner from the
force reading at its start."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from dataset.residuals.choices import Target
from study.methods.entry import Method, StudyRun, TrainJob, TrialContext
from study.methods.names import MethodName

if TYPE_CHECKING:
    from teleop.command_source import CommandSource


def _build(ctx: TrialContext) -> CommandSource:
    from study.methods.refiner_policy import RefinerPolicy

    return RefinerPolicy(ctx.backbone, ctx.model, **ctx.policy_kwargs())


def _load(run: str) -> Any:
    from study.training.train_refiner import load_refiner

    return load_refiner(run)


def _train(job: TrainJob) -> None:
    from core.run.run_folder import checkpoint_step
    from study.training.train_refiner import RefinerTrainConfig, train_refiner

    if checkpoint_step(job.run) >= job.refiner_steps:
        return
    assert job.residuals is not None
    job.log(f"[{job.task}] training the refiner ({job.refiner_steps} steps)")
    train_refiner(
        job.residuals,
        job.run,
        RefinerTrainConfig(steps=job.refiner_steps),
        resume=(job.run / "config.json").exists(),
        progress=False,
        log=job.log,
    )


REFINER = Method(
    MethodName.REFINER,
    _build,
    "--refiner",
    _load,
    study_run=StudyRun("refiner", _train, Target.DESIRED),
)
