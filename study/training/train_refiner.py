"""Train the chunk refiner on a residual dataset: pairs (A0, A1 - A0, force at the chunk start).

Checkpoints, ``--resume``, the run's status and interruption (SIGINT, SIGTERM: a checkpoint of
the steps done) work as for the adapter (``adapter/train.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from adapter.checkpoint import (
    keep_interrupted,
    load_weights,
    resume_from_checkpoint,
    save_checkpoint,
)
from adapter.train import split_episodes
from core.errors import (
    ConfigError,
    InputFileError,
    OutputExistsError,
    require_positive,
    require_seed,
)
from core.run.atomic_file import write_json_atomic
from core.run.data_parallel import Objective
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import Precision, stored_training
from core.run.processes import require_processes
from core.run.random_state import RandomState
from core.run.resume import check_same_residuals
from core.run.run_folder import CONFIG, latest_checkpoint, load_run_config
from core.run.run_status import write_status
from core.run.settings_check import check_resumed_training
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer
from dataset.residuals.store import ResidualDataset, check_residual_set
from dataset.torch_threads import use_training_threads
from study.training.refiner import ChunkRefiner, RefinerConfig


@dataclass(frozen=True)
class RefinerTrainConfig:
    steps: int = 3000
    batch_size: int = 64
    lr: float = 3e-4
    seed: int = 0
    val_fraction: float = 0.2
    checkpoint_every: int = 500
    precision: str = Precision.BFLOAT16.value
    """The dtype the loss is computed in (``core.run.precision``); weights stay float32."""
    processes: int = 1
    """Processes computing each batch's gradient, one thread each (``core.run.data_parallel``):
    the same batch and steps; the draws inside the loss, and so the weights, differ with it."""

    def __post_init__(self) -> None:
        Precision.parse(self.precision)
        require_processes(self.processes)
        require_positive("--steps", self.steps)
        require_positive("batch_size", self.batch_size)
        require_positive("lr", self.lr)
        require_positive("checkpoint_every", self.checkpoint_every)
        require_seed("--seed", self.seed)
        if not 0.0 <= self.val_fraction < 1.0:
            raise ConfigError(f"val_fraction must be in [0, 1), got {self.val_fraction}")


def _bridge_loss(model: ChunkRefiner, batch: tuple[torch.Tensor, ...]) -> torch.Tensor:
    return model.bridge_loss(*batch)


def _masked_steps(batch: tuple[torch.Tensor, ...]) -> float:
    """The steps inside their episodes: the count the bridge loss averages over."""
    return float(batch[3].sum())


BRIDGE_OBJECTIVE = Objective(_bridge_loss, _masked_steps)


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
    resume: bool = False,
    progress: bool = True,
    log: Callable[[str], None] = print,
    given: Collection[str] | None = None,
) -> dict:
    """Train into ``run`` (new, or continued with ``resume``: settings of ``cfg`` other than
    the run's, those in ``given`` or all, are refused); returns the last metrics."""
    residuals, run = Path(residuals), Path(run)
    manifest, stats = check_residual_set(residuals)
    if run.exists() and not resume:
        raise OutputExistsError(run)
    dims = {
        "action_dim": len(manifest["action_names"]),
        "force_dim": len(manifest["force_names"]),
        "horizon": int(manifest["config"]["horizon"]),
    }
    if resume:
        saved = load_run_config(run)
        model_cfg = refiner_config_of(run, saved)
        check_same_residuals(run, saved, manifest, residuals, dims, model_cfg.to_dict())
        check_resumed_training(run / CONFIG, saved.get("train"), asdict(cfg), given)
        cfg = RefinerTrainConfig(**{**stored_training(saved["train"]), "steps": cfg.steps})
    else:
        model_cfg = RefinerConfig(**{**(model_cfg or RefinerConfig()).to_dict(), **dims})
    use_training_threads()
    torch.manual_seed(cfg.seed)
    train_eps, val_eps = split_episodes(
        int(manifest["counts"]["episodes"]), cfg.val_fraction, cfg.seed
    )
    a0, res, force, mask = _pairs(ResidualDataset(residuals, train_eps))
    if len(a0) == 0:
        raise InputFileError(residuals, "has no chunks")
    model = ChunkRefiner(model_cfg)
    model.set_statistics(stats)
    optimizer = make_optimizer(model.parameters(), cfg.lr, 1e-4)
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
                    "refiner": model_cfg.to_dict(),
                    "train": asdict(cfg),
                    "residuals": str(residuals),
                    "manifest": manifest,
                    "split": {"train": train_eps, "validation": val_eps},
                },
            )
        write_status(run, start, cfg.steps)
        gen = torch.Generator().manual_seed(cfg.seed + start)
        if random is not None:  # draw on as the uninterrupted run would
            random.restore(generator=gen)
        settings = LoopSettings(
            cfg.steps, 1.0, cfg.precision, desc="train-refiner", progress=progress,
            processes=cfg.processes, seed=cfg.seed,
        )  # fmt: skip

        def draw() -> tuple[torch.Tensor, ...]:
            idx = torch.randint(len(a0), (cfg.batch_size,), generator=gen)
            return a0[idx], res[idx], force[idx], mask[idx]

        def after(step: int, loss: float) -> None:
            if step % cfg.checkpoint_every == 0 or step == cfg.steps:
                state = {"train_loss": loss}
                save_checkpoint(run, step, model, optimizer, state, RandomState.capture(gen))
                write_status(run, step, cfg.steps)
                if not progress:  # the bar's stand-in in a log
                    log(f"{run}: step {step} of {cfg.steps}, loss {loss:.4f}")

        loop = TrainLoop(settings, model, optimizer, guard)
        step, loss_value = loop.run(start, draw, BRIDGE_OBJECTIVE, after)
        if step == start:
            loss_value = float(metrics.get("train_loss", "nan"))
        keep_interrupted(
            run,
            step,
            cfg.steps,
            cfg.checkpoint_every,
            lambda state: save_checkpoint(
                run, step, model, optimizer, state, RandomState.capture(gen)
            ),
            {"train_loss": loss_value},
            guard,
        )
    return {"step": step, "train_loss": loss_value}


def refiner_config_of(run: Path, config: dict) -> RefinerConfig:
    """The refiner's configuration in a run's ``config.json``, checked."""
    if "refiner" not in config:
        raise InputFileError(run, "not a refiner run (no 'refiner' in config.json)")
    try:
        return RefinerConfig(**config["refiner"])
    except TypeError as exc:
        raise InputFileError(run / CONFIG, f"not a refiner configuration ({exc})") from None


def load_refiner(run: str | Path) -> ChunkRefiner:
    run = Path(run)
    model = ChunkRefiner(refiner_config_of(run, load_run_config(run)))
    folder = latest_checkpoint(run)
    if folder is None:
        raise InputFileError(run, "has no checkpoint yet")
    load_weights(model, folder)
    return model.eval()
