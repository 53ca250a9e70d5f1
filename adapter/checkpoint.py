"""Adapter checkpoints: safetensors for the weights and the optimiser, JSON for the rest.

RUN/config.json                      adapter config, training config, residual manifest
RUN/checkpoints/step_NNNNNNN/        model.safetensors, optimizer.safetensors, state.json
RUN/latest.json                      which checkpoint is the newest
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import torch
from safetensors.torch import load_file, save_file

from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter
from teleop.errors import InputFileError

CONFIG = "config.json"
LATEST = "latest.json"


def save_checkpoint(
    run: Path, step: int, model: ResidualAdapter, optimizer: torch.optim.Optimizer, state: dict
) -> Path:
    """Write one checkpoint atomically and point ``latest.json`` at it."""
    folder = run / "checkpoints" / f"step_{step:07d}"
    tmp = folder.with_name(folder.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    save_file(
        {k: v.detach().contiguous() for k, v in model.state_dict().items()},
        tmp / "model.safetensors",
    )
    opt = optimizer.state_dict()
    tensors, meta = {}, {"param_groups": opt["param_groups"], "state": {}}
    for pid, pstate in opt["state"].items():
        meta["state"][str(pid)] = {}
        for key, value in pstate.items():
            if torch.is_tensor(value):
                tensors[f"{pid}.{key}"] = value.detach().contiguous()
            else:
                meta["state"][str(pid)][key] = value
    save_file(tensors, tmp / "optimizer.safetensors")
    (tmp / "optimizer.json").write_text(json.dumps(meta))
    (tmp / "state.json").write_text(json.dumps({"step": step, **state}, indent=1))
    shutil.rmtree(folder, ignore_errors=True)
    tmp.rename(folder)
    latest = run / LATEST
    latest.with_suffix(".tmp").write_text(json.dumps({"checkpoint": folder.name, "step": step}))
    os.replace(latest.with_suffix(".tmp"), latest)
    return folder


def latest_checkpoint(run: Path) -> Path | None:
    path = run / LATEST
    if not path.exists():
        return None
    try:
        return run / "checkpoints" / json.loads(path.read_text())["checkpoint"]
    except (ValueError, KeyError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None


def checkpoint_step(run: Path) -> int:
    """Training steps behind the newest checkpoint of ``run`` (0 when it has none)."""
    path = run / LATEST
    if not path.exists():
        return 0
    try:
        return int(json.loads(path.read_text())["step"])
    except (ValueError, KeyError) as exc:
        raise InputFileError(path, f"unreadable ({exc})") from None


def load_run_config(run: Path) -> dict:
    try:
        return json.loads((run / CONFIG).read_text())
    except FileNotFoundError:
        raise InputFileError(run, "not an adapter run (no config.json)") from None
    except ValueError as exc:
        raise InputFileError(run / CONFIG, f"unreadable ({exc})") from None


def load_adapter(run: str | Path, checkpoint: Path | None = None) -> ResidualAdapter:
    """The adapter of a run (its latest checkpoint unless one is named), in eval mode."""
    run = Path(run)
    config = AdapterConfig.from_dict(load_run_config(run)["adapter"])
    folder = checkpoint or latest_checkpoint(run)
    if folder is None:
        raise InputFileError(run, "has no checkpoint yet")
    model = ResidualAdapter(config)
    try:
        model.load_state_dict(load_file(folder / "model.safetensors"))
    except (OSError, RuntimeError) as exc:
        raise InputFileError(folder, f"cannot load the weights ({exc})") from None
    return model.eval()


def load_optimizer(folder: Path, optimizer: torch.optim.Optimizer) -> dict:
    """Restore the optimiser; returns the checkpoint's ``state.json``."""
    tensors = load_file(folder / "optimizer.safetensors")
    meta = json.loads((folder / "optimizer.json").read_text())
    state = {}
    for pid, extra in meta["state"].items():
        entry = dict(extra)
        for key, value in tensors.items():
            owner, _, name = key.partition(".")
            if owner == pid:
                entry[name] = value
        state[int(pid)] = entry
    optimizer.load_state_dict({"state": state, "param_groups": meta["param_groups"]})
    return json.loads((folder / "state.json").read_text())
