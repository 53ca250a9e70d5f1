"""Train the residual adapter on a residual dataset; the backbone stays frozen (it is not here).

Loss: mean squared error between a_res / scale and clip(target / scale, -1, 1), weighted by
``contact_weight`` on contact samples (zero targets dominate the data otherwise). The
validation split holds out whole episodes. Two generic extension points serve variants built
elsewhere: ``model_factory`` (a subclass of the adapter) and ``conditioning`` (a fixed
per-episode vector given to the model as one more input).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Sequence
from dataclasses import asdict
from functools import partial
from pathlib import Path

import numpy as np
import torch

from adapter.batching import Batch, ChunkBatcher
from adapter.checkpoint import (
    adapter_config_of,
    keep_interrupted,
    load_weights,
    resume_from_checkpoint,
    save_checkpoint,
)
from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter, parameter_count
from adapter.train_config import TrainConfig
from core.errors import ConfigError, InputFileError, OutputExistsError
from core.run.atomic_file import write_json_atomic
from core.run.data_parallel import Objective
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import stored_training
from core.run.random_state import RandomState
from core.run.resume import check_same_residuals
from core.run.run_folder import CONFIG, latest_checkpoint, load_run_config
from core.run.run_status import write_status
from core.run.settings_check import check_resumed_training
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer
from dataset.residuals.store import ResidualDataset
from dataset.residuals.union import open_residual_sets
from dataset.torch_threads import use_training_threads


def split_episodes(count: int, fraction: float, seed: int) -> tuple[list[int], list[int]]:
    """(train, validation) episode indices; validation holds whole episodes."""
    order = np.random.default_rng(seed).permutation(count).tolist()
    n_val = min(count - 1, max(1, math.ceil(fraction * count))) if count > 1 and fraction else 0
    return sorted(order[n_val:]), sorted(order[:n_val])


def predict(model: ResidualAdapter, batch: Batch) -> torch.Tensor:
    """a_res (B, A) of a batch; its per-sample conditioning, if any, is the model's last input."""
    extra = () if batch.extra is None else (batch.extra,)
    return model(batch.chunks, batch.group, batch.forces, batch.step, *extra)


def weighted_loss(model: ResidualAdapter, batch: Batch, contact_weight: float) -> torch.Tensor:
    pred = predict(model, batch) / model.scale
    target = (batch.target / model.scale).clamp(-1.0, 1.0)
    weight = 1.0 + (contact_weight - 1.0) * batch.contact.float()
    return (weight[:, None] * (pred - target) ** 2).mean()


VAL_BATCHES = 8
"""Validation batches drawn (with a fixed seed) from the held-out episodes at each evaluation."""


@torch.no_grad()
def evaluate(
    model: ResidualAdapter,
    data: ResidualDataset,
    cfg: TrainConfig,
    conditioning: dict[int, np.ndarray] | None = None,
) -> dict:
    model.eval()
    batcher = ChunkBatcher(
        data, cfg.chunks_per_batch, cfg.steps_per_chunk, seed=12345, conditioning=conditioning
    )
    total, contact_se, contact_n = 0.0, 0.0, 0
    for _ in range(VAL_BATCHES):
        batch = batcher.sample().to(cfg.device)
        total += float(weighted_loss(model, batch, cfg.contact_weight))
        pred = predict(model, batch)
        mask = batch.contact
        contact_se += float(((pred - batch.target)[mask] ** 2).sum())
        contact_n += int(mask.sum()) * pred.shape[1]
    model.train()
    return {"loss": total / VAL_BATCHES, "contact_rmse": math.sqrt(contact_se / max(contact_n, 1))}


def _init_config(init: Path, dims: dict) -> AdapterConfig:
    """The architecture of the ``--init`` run, which must have a checkpoint and the same
    dimensions as the residual sets."""
    config = adapter_config_of(init, load_run_config(init))
    if latest_checkpoint(init) is None:
        raise InputFileError(init, "--init: has no checkpoint yet")
    for key, value in dims.items():
        if config.to_dict().get(key) != value:
            raise ConfigError(
                f"--init {init}: {key} {config.to_dict().get(key)}, the residuals need {value}"
            )
    return config


def train_adapter(
    residuals: str | Path | Sequence[str | Path],
    run: str | Path,
    cfg: TrainConfig,
    adapter: AdapterConfig | None = None,
    *,
    resume: bool = False,
    progress: bool = True,
    model_factory: Callable[[AdapterConfig], ResidualAdapter] = ResidualAdapter,
    conditioning: dict[int, np.ndarray] | None = None,
    run_info: dict | None = None,
    log: Callable[[str], None] = print,
    init: str | Path | None = None,
    given: Collection[str] | None = None,
) -> dict:
    """Train into ``run``; returns the last metrics. ``resume`` continues from its latest,
    refusing settings of ``cfg`` other than the run's (those in ``given``; None: all).

    ``residuals`` may name several residual sets (demonstrations and corrections): they are
    checked for compatibility and trained on as one (``dataset.residuals.union``). ``init``
    (a finished run) starts from its latest weights and its architecture; its normalisation
    and residual bound come with the weights (they are buffers of the model), so the union's
    statistics do not re-scale what it learned.

    ``model_factory`` builds the model from its config (the adapter by default);
    ``conditioning`` maps every episode index of the residual set to a fixed vector that each
    of its samples passes to the model; ``run_info`` is added to ``config.json``. The residual
    set is checked whole first; ``resume`` checks the run was trained on it and ``log``s the
    step it resumes from. SIGINT or SIGTERM saves a checkpoint of the steps done, marks the
    run unfinished and raises ``Interrupted``.
    """
    roots = [residuals] if isinstance(residuals, str | Path) else list(residuals)
    sets = open_residual_sets(roots)  # every episode file of every set, before any work
    manifest, stats = sets.manifest, sets.stats
    residuals, run = sets.roots[0] if len(sets.roots) == 1 else sets.roots, Path(run)
    if run.exists() and not resume:
        raise OutputExistsError(run)
    dims = {
        "action_dim": len(manifest["action_names"]),
        "force_dim": len(manifest["force_names"]),
        "horizon": int(manifest["config"]["horizon"]),
        "window": int(manifest["config"]["window"]),
    }
    saved: dict = {}
    if resume:
        saved = load_run_config(run)
        adapter = adapter_config_of(run, saved)
        check_same_residuals(run, saved, manifest, residuals, dims, adapter.to_dict())
        check_resumed_training(run / CONFIG, saved.get("train"), asdict(cfg), given)
        try:
            stored = stored_training(saved["train"])
            cfg = TrainConfig(**{**stored, "steps": cfg.steps, "device": cfg.device})
        except (KeyError, TypeError) as exc:
            raise InputFileError(run / CONFIG, f"no training configuration ({exc})") from None
    else:
        if init is not None:
            adapter = _init_config(Path(init), dims)
        adapter = AdapterConfig(**{**(adapter or AdapterConfig()).to_dict(), **dims})
    use_training_threads()
    torch.manual_seed(cfg.seed)
    train_eps, val_eps = split_episodes(
        int(manifest["counts"]["episodes"]), cfg.val_fraction, cfg.seed
    )
    if conditioning is not None:
        missing = sorted(set(train_eps + val_eps) - set(conditioning))
        if missing:
            raise ConfigError(f"no conditioning for episodes {missing} of {residuals}")
    train_data = ResidualDataset(sets, train_eps)
    val_data = ResidualDataset(sets, val_eps) if val_eps else None
    if len(train_data) == 0:
        raise InputFileError(sets.roots[0], "has no training samples")
    model = model_factory(adapter)
    model.set_statistics(stats)
    if init is not None and not resume:
        load_weights(model, latest_checkpoint(Path(init)))  # checked by _init_config
    model.to(cfg.device)
    optimizer = make_optimizer(model.parameters(), cfg.lr, cfg.weight_decay, cfg.device)
    start, metrics, random = 0, {}, None
    if resume:
        start, metrics, random = resume_from_checkpoint(run, cfg.steps, model, optimizer, log)
        if start >= cfg.steps:
            write_status(run, start, cfg.steps)
            return metrics
    with InterruptGuard() as guard:
        if not resume:
            run.mkdir()
            write_json_atomic(
                run / CONFIG,
                {
                    "adapter": adapter.to_dict(),
                    "train": asdict(cfg),
                    "residuals": (
                        str(residuals) if isinstance(residuals, Path) else list(map(str, residuals))
                    ),
                    **({"init": str(init)} if init is not None else {}),
                    "manifest": manifest,
                    "parameters": parameter_count(model),
                    "split": {"train": train_eps, "validation": val_eps},
                    **(run_info or {}),
                },
            )
        write_status(run, start, cfg.steps)
        batcher = ChunkBatcher(
            train_data, cfg.chunks_per_batch, cfg.steps_per_chunk, cfg.seed + start, conditioning
        )
        if random is not None:  # draw on as the uninterrupted run would
            random.restore(numpy_rng=batcher.rng)
        settings = LoopSettings(
            cfg.steps, 1.0, cfg.precision, cfg.device, "train-adapter", progress,
            processes=cfg.processes, seed=cfg.seed,
        )  # fmt: skip

        def draw() -> Batch:
            return batcher.sample().to(cfg.device)

        objective = Objective(partial(weighted_loss, contact_weight=cfg.contact_weight))

        def after(step: int, loss: float) -> None:
            nonlocal metrics
            metrics = {"step": step, "train_loss": loss}
            done = step >= cfg.steps
            if step % cfg.eval_every == 0 or done:
                metrics["fit_loss"] = evaluate(model, train_data, cfg, conditioning)["loss"]
                if val_data is not None:
                    val = evaluate(model, val_data, cfg, conditioning)
                    metrics.update({f"val_{k}": v for k, v in val.items()})
            if step % cfg.checkpoint_every == 0 or done:
                save_checkpoint(run, step, model, optimizer, metrics, _random(batcher))
                write_status(run, step, cfg.steps)
                if not progress:  # the bar's stand-in in a log
                    log(f"{run}: step {step} of {cfg.steps}, {_losses(metrics)}")

        loop = TrainLoop(settings, model, optimizer, guard)
        step, _ = loop.run(start, draw, objective, after)
        keep_interrupted(
            run,
            step,
            cfg.steps,
            cfg.checkpoint_every,
            lambda state: save_checkpoint(run, step, model, optimizer, state, _random(batcher)),
            metrics,
            guard,
        )
    return metrics


def _losses(metrics: dict) -> str:
    """``loss 0.0123, val 0.0456``: the training loss and, where measured, the validation's."""
    text = f"loss {metrics['train_loss']:.4f}"
    return text + (f", val {metrics['val_loss']:.4f}" if "val_loss" in metrics else "")


def _random(batcher: ChunkBatcher) -> RandomState:
    return RandomState.capture(numpy_rng=batcher.rng)
