"""Train the chunk refiner on a residual dataset: pairs (A0, A1 - A0, force at the chunk start)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import load_file
from tqdm import tqdm

from adapter.checkpoint import CONFIG, latest_checkpoint, save_checkpoint
from adapter.train import split_episodes
from dataset.residual_store import ResidualDataset, read_json
from study.refiner import ChunkRefiner, RefinerConfig
from teleop.errors import InputFileError, OutputExistsError


@dataclass(frozen=True)
class RefinerTrainConfig:
    steps: int = 3000
    batch_size: int = 64
    lr: float = 3e-4
    seed: int = 0
    val_fraction: float = 0.2


def _pairs(data: ResidualDataset):
    a0, res, force, mask = [], [], [], []
    for ep in data.episodes.values():
        valid = np.isfinite(ep.targets[..., 0])
        a0.append(ep.chunks)
        res.append(np.nan_to_num(ep.targets))
        force.append(ep.forces[np.minimum(ep.start, len(ep.forces) - 1)])
        mask.append(valid)
    f32 = torch.float32
    return (
        torch.as_tensor(np.concatenate(a0), dtype=f32),
        torch.as_tensor(np.concatenate(res), dtype=f32),
        torch.as_tensor(np.concatenate(force), dtype=f32),
        torch.as_tensor(np.concatenate(mask), dtype=f32),
    )


def train_refiner(
    residuals: str | Path,
    run: str | Path,
    cfg: RefinerTrainConfig,
    model_cfg: RefinerConfig | None = None,
    *,
    progress: bool = True,
) -> dict:
    residuals, run = Path(residuals), Path(run)
    if run.exists():
        raise OutputExistsError(run)
    manifest = read_json(residuals / "manifest.json")
    stats = read_json(residuals / "stats.json")
    dims = {
        "action_dim": len(manifest["action_names"]),
        "force_dim": len(manifest["force_names"]),
        "horizon": int(manifest["config"]["horizon"]),
    }
    model_cfg = RefinerConfig(**{**(model_cfg or RefinerConfig()).to_dict(), **dims})
    torch.manual_seed(cfg.seed)
    train_eps, val_eps = split_episodes(
        int(manifest["counts"]["episodes"]), cfg.val_fraction, cfg.seed
    )
    a0, res, force, mask = _pairs(ResidualDataset(residuals, train_eps))
    if len(a0) == 0:
        raise InputFileError(residuals, "has no chunks")
    model = ChunkRefiner(model_cfg)
    model.set_statistics(stats)
    optimizer = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=1e-4)
    run.mkdir(parents=True)
    (run / CONFIG).write_text(
        json.dumps(
            {
                "refiner": model_cfg.to_dict(),
                "train": asdict(cfg),
                "manifest": manifest,
                "split": {"train": train_eps, "validation": val_eps},
            },
            indent=1,
        )
    )
    gen = torch.Generator().manual_seed(cfg.seed)
    loss_value = float("nan")
    for _ in tqdm(range(cfg.steps), desc="train-refiner", disable=not progress):
        idx = torch.randint(len(a0), (cfg.batch_size,), generator=gen)
        loss = model.bridge_loss(a0[idx], res[idx], force[idx], mask[idx])
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        optimizer.step()
        loss_value = float(loss.detach())
    metrics = {"step": cfg.steps, "train_loss": loss_value}
    save_checkpoint(run, cfg.steps, model, optimizer, metrics)
    return metrics


def load_refiner(run: str | Path) -> ChunkRefiner:
    run = Path(run)
    config = json.loads((run / CONFIG).read_text())
    if "refiner" not in config:
        raise InputFileError(run, "not a refiner run")
    model = ChunkRefiner(RefinerConfig(**config["refiner"]))
    folder = latest_checkpoint(run)
    if folder is None:
        raise InputFileError(run, "has no checkpoint yet")
    model.load_state_dict(load_file(folder / "model.safetensors"))
    return model.eval()
