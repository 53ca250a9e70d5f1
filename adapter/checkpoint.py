"""Adapter checkpoints: safetensors for the weights and the optimiser, JSON for the rest.

RUN/config.json                      adapter config, training config, residual manifest,
                                     status (steps done of steps planned: core.run.run_status)
RUN/checkpoints/step_NNNNNNN/        model.safetensors, optimizer.safetensors, state.json,
                                     random_state.json (core.run.random_state)
RUN/latest.json                      which checkpoint is the newest

A checkpoint is built in ``step_NNNNNNN.partial`` and renamed when whole, and ``latest.json``
is replaced atomically, so a crash, a kill or a full disk never leaves one that looks finished.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file
from torch import nn

from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter
from core.errors import ConfigError, InputFileError
from core.partial import partial_path
from core.run.atomic_file import write_failure, write_json_atomic
from core.run.random_state import RandomState
from core.run.resume import resume_point
from core.run.run_folder import CONFIG, LATEST, latest_checkpoint, load_run_config


def save_checkpoint(
    run: Path,
    step: int,
    model: nn.Module,
    optimizer: torch.optim.Optimizer,
    state: dict,
    random: RandomState | None = None,
) -> Path:
    """Write one checkpoint atomically and point ``latest.json`` at it (with the loop's
    ``random`` streams, for a bitwise resume). On failure (a full disk) nothing of it is left
    and the previous checkpoints stay."""
    folder = run / "checkpoints" / f"step_{step:07d}"
    tmp = partial_path(folder)
    try:
        _write_checkpoint(tmp, step, model, optimizer, state, random)
    except BaseException as exc:  # an interrupt too: never a half-written folder
        shutil.rmtree(tmp, ignore_errors=True)
        failure = write_failure(tmp.with_name(folder.name), exc)
        if failure is not None:
            raise failure from None
        raise
    shutil.rmtree(folder, ignore_errors=True)
    tmp.rename(folder)
    write_json_atomic(run / LATEST, {"checkpoint": folder.name, "step": step})
    return folder


def _write_checkpoint(
    tmp: Path,
    step: int,
    model: nn.Module,
    optimizer: torch.optim.Optimizer,
    state: dict,
    random: RandomState | None,
) -> None:
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    save_file(
        {k: v.detach().contiguous() for k, v in model.state_dict().items()},
        tmp / "model.safetensors",
    )
    save_optimizer(tmp, optimizer, {"step": step, **state}, random)


def save_optimizer(
    folder: Path,
    optimizer: torch.optim.Optimizer,
    state: dict,
    random: RandomState | None = None,
) -> None:
    """``optimizer.safetensors`` (its tensors), ``optimizer.json`` (the rest), ``state.json``
    (``state``: the step and metrics) and, given ``random``, ``random_state.json`` into
    ``folder``; see ``load_optimizer``."""
    opt = optimizer.state_dict()
    tensors, meta = {}, {"param_groups": opt["param_groups"], "state": {}}
    for pid, pstate in opt["state"].items():
        meta["state"][str(pid)] = {}
        for key, value in pstate.items():
            if torch.is_tensor(value):
                tensors[f"{pid}.{key}"] = value.detach().contiguous()
            else:
                meta["state"][str(pid)][key] = value
    save_file(tensors, folder / "optimizer.safetensors")
    (folder / "optimizer.json").write_text(json.dumps(meta))
    (folder / "state.json").write_text(json.dumps(state, indent=1))
    if random is not None:
        random.save(folder)


def adapter_config_of(run: Path, config: dict) -> AdapterConfig:
    """The adapter's configuration in a run's ``config.json``, checked."""
    try:
        return AdapterConfig.from_dict(config["adapter"])
    except (KeyError, TypeError, ConfigError) as exc:
        raise InputFileError(run / CONFIG, f"not an adapter configuration ({exc})") from None


def load_weights(model: nn.Module, folder: Path) -> None:
    """Load ``folder/model.safetensors`` into ``model``; a damaged file or other shapes give
    one InputFileError naming it."""
    path = folder / "model.safetensors"
    try:
        model.load_state_dict(load_file(path))
    except (OSError, RuntimeError, SafetensorError) as exc:
        problem = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputFileError(path, f"cannot load the weights ({problem})") from None


def load_adapter(run: str | Path, checkpoint: Path | None = None) -> ResidualAdapter:
    """The adapter of a run (its latest checkpoint unless one is named), in eval mode."""
    run = Path(run)
    config = adapter_config_of(run, load_run_config(run))
    folder = checkpoint or latest_checkpoint(run)
    if folder is None:
        raise InputFileError(run, "has no checkpoint yet")
    model = ResidualAdapter(config)
    load_weights(model, folder)
    return model.eval()


def load_optimizer(folder: Path, optimizer: torch.optim.Optimizer) -> dict:
    """Restore the optimiser; returns the checkpoint's ``state.json``."""
    try:
        tensors = load_file(folder / "optimizer.safetensors")
        meta = json.loads((folder / "optimizer.json").read_text())
        state_json = json.loads((folder / "state.json").read_text())
    except (OSError, ValueError, SafetensorError) as exc:
        raise InputFileError(folder, f"damaged checkpoint ({exc})") from None
    state = {}
    for pid, extra in meta["state"].items():
        entry = dict(extra)
        for key, value in tensors.items():
            owner, _, name = key.partition(".")
            if owner == pid:
                entry[name] = value
        state[int(pid)] = entry
    try:
        optimizer.load_state_dict({"state": state, "param_groups": meta["param_groups"]})
    except (KeyError, ValueError, RuntimeError) as exc:
        raise InputFileError(folder, f"optimiser state of another model ({exc})") from None
    return state_json


def resume_from_checkpoint(
    run: Path,
    steps: int,
    model: nn.Module,
    optimizer: torch.optim.Optimizer,
    log: Callable[[str], None],
) -> tuple[int, dict, RandomState | None]:
    """Load the newest checkpoint of ``run`` into ``model`` and ``optimizer``: (its step, its
    metrics, its random streams, None where it keeps none); says which through ``log``."""
    start, metrics = resume_point(run, steps, log)
    folder = latest_checkpoint(run)
    if folder is None:
        return start, metrics, None
    load_weights(model, folder)
    load_optimizer(folder, optimizer)
    return start, metrics, RandomState.load(folder)


def keep_interrupted(
    run: Path,
    step: int,
    steps: int,
    checkpoint_every: int,
    save: Callable[[dict], None],
    state: dict,
    guard,
) -> None:
    """After a training loop: when a signal stopped it short of ``steps``, keep a checkpoint
    of the steps done (``save(state)`` with ``interrupted``, unless the loop just kept one),
    mark the run unfinished and raise ``Interrupted`` through ``guard``; else nothing."""
    from core.run.run_status import write_status

    if guard.signum is None or step >= steps:
        return
    if latest_checkpoint(run) is None or step % checkpoint_every:
        save({**state, "interrupted": True})
    write_status(run, step, steps)
    guard.raise_if_interrupted(
        f"{run}: checkpoint of step {step} of {steps} kept, marked unfinished; "
        "continue with --resume"
    )
