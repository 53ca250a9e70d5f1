"""Train the residual adapter on a residual dataset; the backbone stays frozen (it is not here).

Loss: mean squared error between a_res / scale and clip(target / scale, -1, 1), weighted by
``contact_weight`` on contact samples (zero targets dominate the data otherwise). The
validation split holds out whole episodes.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from adapter.batching import Batch, ChunkBatcher
from adapter.checkpoint import CONFIG, latest_checkpoint, load_optimizer, save_checkpoint
from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter, parameter_count
from dataset.residual_store import ResidualDataset, read_json
from teleop.errors import ConfigError, InputFileError, OutputExistsError


@dataclass(frozen=True)
class TrainConfig:
    steps: int = 10000
    """Sized for about 10 minutes on a 2-core CPU at the default batch (128 samples): about
    18 steps/s."""
    chunks_per_batch: int = 16
    steps_per_chunk: int = 8
    """Batch size = chunks_per_batch * steps_per_chunk samples."""
    lr: float = 3e-4
    weight_decay: float = 1e-4
    contact_weight: float = 5.0
    val_fraction: float = 0.2
    seed: int = 0
    eval_every: int = 500
    checkpoint_every: int = 500
    device: str = "cpu"

    def __post_init__(self) -> None:
        if self.steps < 1 or self.chunks_per_batch < 1 or self.steps_per_chunk < 1:
            raise ConfigError("--steps and the batch shape must be at least 1")
        if not 0.0 <= self.val_fraction < 1.0:
            raise ConfigError(f"val_fraction must be in [0, 1), got {self.val_fraction}")


def split_episodes(count: int, fraction: float, seed: int) -> tuple[list[int], list[int]]:
    """(train, validation) episode indices; validation holds whole episodes."""
    order = np.random.default_rng(seed).permutation(count).tolist()
    n_val = min(count - 1, max(1, math.ceil(fraction * count))) if count > 1 and fraction else 0
    return sorted(order[n_val:]), sorted(order[:n_val])


def weighted_loss(model: ResidualAdapter, batch: Batch, contact_weight: float) -> torch.Tensor:
    pred = model(batch.chunks, batch.group, batch.forces, batch.step) / model.scale
    target = (batch.target / model.scale).clamp(-1.0, 1.0)
    weight = 1.0 + (contact_weight - 1.0) * batch.contact.float()
    return (weight[:, None] * (pred - target) ** 2).mean()


VAL_BATCHES = 8
"""Validation batches drawn (with a fixed seed) from the held-out episodes at each evaluation."""


@torch.no_grad()
def evaluate(model: ResidualAdapter, data: ResidualDataset, cfg: TrainConfig) -> dict:
    model.eval()
    batcher = ChunkBatcher(data, cfg.chunks_per_batch, cfg.steps_per_chunk, seed=12345)
    total, contact_se, contact_n = 0.0, 0.0, 0
    for _ in range(VAL_BATCHES):
        batch = batcher.sample().to(cfg.device)
        total += float(weighted_loss(model, batch, cfg.contact_weight))
        pred = model(batch.chunks, batch.group, batch.forces, batch.step)
        mask = batch.contact
        contact_se += float(((pred - batch.target)[mask] ** 2).sum())
        contact_n += int(mask.sum()) * pred.shape[1]
    model.train()
    return {"loss": total / VAL_BATCHES, "contact_rmse": math.sqrt(contact_se / max(contact_n, 1))}


def train_adapter(
    residuals: str | Path,
    run: str | Path,
    cfg: TrainConfig,
    adapter: AdapterConfig | None = None,
    *,
    resume: bool = False,
    progress: bool = True,
) -> dict:
    """Train into ``run``; returns the last metrics. ``resume`` continues from its latest."""
    residuals, run = Path(residuals), Path(run)
    manifest = read_json(residuals / "manifest.json")
    stats = read_json(residuals / "stats.json")
    if run.exists() and not resume:
        raise OutputExistsError(run)
    if resume and not (run / CONFIG).exists():
        raise InputFileError(run, "nothing to resume (no config.json)")
    dims = {
        "action_dim": len(manifest["action_names"]),
        "force_dim": len(manifest["force_names"]),
        "horizon": int(manifest["config"]["horizon"]),
        "window": int(manifest["config"]["window"]),
    }
    if resume:
        saved = json.loads((run / CONFIG).read_text())
        adapter = AdapterConfig.from_dict(saved["adapter"])
        cfg = TrainConfig(**{**saved["train"], "steps": cfg.steps, "device": cfg.device})
    else:
        adapter = AdapterConfig(**{**(adapter or AdapterConfig()).to_dict(), **dims})
    torch.manual_seed(cfg.seed)
    train_eps, val_eps = split_episodes(
        int(manifest["counts"]["episodes"]), cfg.val_fraction, cfg.seed
    )
    train_data = ResidualDataset(residuals, train_eps)
    val_data = ResidualDataset(residuals, val_eps) if val_eps else None
    if len(train_data) == 0:
        raise InputFileError(residuals, "has no training samples")
    model = ResidualAdapter(adapter)
    model.set_statistics(stats)
    model.to(cfg.device)
    optimizer = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    start = 0
    if resume:
        folder = latest_checkpoint(run)
        if folder is not None:
            from safetensors.torch import load_file

            model.load_state_dict(load_file(folder / "model.safetensors"))
            start = int(load_optimizer(folder, optimizer)["step"])
    else:
        run.mkdir(parents=True)
        (run / CONFIG).write_text(
            json.dumps(
                {
                    "adapter": adapter.to_dict(),
                    "train": asdict(cfg),
                    "residuals": str(residuals),
                    "manifest": manifest,
                    "parameters": parameter_count(model),
                    "split": {"train": train_eps, "validation": val_eps},
                },
                indent=1,
            )
        )
    batcher = ChunkBatcher(train_data, cfg.chunks_per_batch, cfg.steps_per_chunk, cfg.seed + start)
    metrics: dict = {}
    bar = tqdm(total=cfg.steps, initial=start, desc="train-adapter", disable=not progress)
    step = start
    model.train()
    while step < cfg.steps:
        batch = batcher.sample().to(cfg.device)
        loss = weighted_loss(model, batch, cfg.contact_weight)
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        optimizer.step()
        step += 1
        metrics = {"step": step, "train_loss": float(loss.detach())}
        bar.update(1)
        bar.set_postfix(loss=f"{metrics['train_loss']:.4f}")
        done = step >= cfg.steps
        if step % cfg.eval_every == 0 or done:
            metrics["fit_loss"] = evaluate(model, train_data, cfg)["loss"]
            if val_data is not None:
                metrics.update({f"val_{k}": v for k, v in evaluate(model, val_data, cfg).items()})
        if step % cfg.checkpoint_every == 0 or done:
            save_checkpoint(run, step, model, optimizer, metrics)
    bar.close()
    return metrics
