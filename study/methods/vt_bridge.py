"""VT-Bridge: the backbone with the residual adapter, and the methods made of the same adapter
(the executed-target ablation, the held force window diagnostic, the correction loop's)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from adapter.force_update import ForceUpdate
from dataset.residuals.choices import Target
from study.methods.entry import Method, StudyRun, TrainJob, TrialContext
from study.methods.names import MethodName

if TYPE_CHECKING:
    from teleop.command_source import CommandSource


def _build(ctx: TrialContext) -> CommandSource:
    from adapter.policy import SlowFastPolicy

    return SlowFastPolicy(ctx.backbone, ctx.model, **ctx.policy_kwargs())


def _build_chunk_force(ctx: TrialContext) -> CommandSource:
    """The force window held at each chunk's start: a diagnostic of the fast loop."""
    from adapter.policy import SlowFastPolicy

    kwargs = ctx.policy_kwargs()
    return SlowFastPolicy(ctx.backbone, ctx.model, force_update=ForceUpdate.CHUNK, **kwargs)


def _load(run: str) -> Any:
    from adapter.checkpoint import load_adapter

    return load_adapter(run)


def train_adapter_run(job: TrainJob) -> None:
    """Train (or continue) the adapter on its residuals unless it has ``adapter_steps``; on a
    Ray cluster with a GPU it trains there."""
    from core.run.run_folder import checkpoint_step

    if checkpoint_step(job.run) >= job.adapter_steps:
        return
    assert job.residuals is not None and job.target is not None
    job.log(f"[{job.task}] training the adapter ({job.target.value}, {job.adapter_steps} steps)")
    if job.executor is not None and job.executor.has_gpus():  # a GPU node of the cluster
        args = (job.residuals, job.run, job.adapter_steps, "cuda")
        job.executor.run(train_adapter_stage, *args, gpus=1)
    else:
        train_adapter_stage(job.residuals, job.run, job.adapter_steps, "cpu", job.log)


def train_adapter_stage(res: Path, run: Path, steps: int, device: str, log=print) -> None:
    """Train (or continue: a retried Ray task resumes from the latest checkpoint) an adapter."""
    from adapter.train import TrainConfig, train_adapter

    resume = (run / "config.json").exists()
    cfg = TrainConfig(steps=steps, device=device)
    train_adapter(res, run, cfg, resume=resume, progress=False, log=log)


DESIRED_ADAPTER = StudyRun("adapter_desired", train_adapter_run, Target.DESIRED)
EXECUTED_ADAPTER = StudyRun("adapter_executed", train_adapter_run, Target.EXECUTED)

VT_BRIDGE = Method(MethodName.VT_BRIDGE, _build, "--adapter", _load, True, DESIRED_ADAPTER)
VT_BRIDGE_EXECUTED = Method(
    MethodName.VT_BRIDGE_EXECUTED, _build, "--adapter", _load, True, EXECUTED_ADAPTER
)
CORRECTIONS = Method(
    MethodName.CORRECTIONS, _build, "--adapter", _load, True, DESIRED_ADAPTER, by_default=False
)
"""Trained from the vt-bridge adapter by the correction loop; each round's adapter is
evaluated under its own name (``correction_method``)."""
CHUNK_FORCE = Method(
    MethodName.CHUNK_FORCE, _build_chunk_force, "--adapter", _load, True, in_study=False
)
"""``vtb eval --force-update chunk``: run outside the benchmark."""
