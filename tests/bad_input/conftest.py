"""Fixtures built once: a tiny residual set and damaged copies, a finished adapter run of a
few steps and damaged copies, an unfinished run (interrupted by a real SIGTERM)."""

from __future__ import annotations

import json
import shutil
import signal
from pathlib import Path
from types import SimpleNamespace

import pytest

from adapter.train import TrainConfig, train_adapter
from core.errors import Interrupted
from tests.adapter.test_train import SMALL
from tests.bad_input.refusal import signal_when
from tests.bad_input.residual_fixture import synthetic_residuals
from vtb.cli import main

FEW = TrainConfig(steps=3, chunks_per_batch=2, steps_per_chunk=4, eval_every=3, checkpoint_every=3)


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


@pytest.fixture(scope="session")
def fx(tmp_path_factory) -> SimpleNamespace:
    base = tmp_path_factory.mktemp("bad_input")
    res = synthetic_residuals(base / "res")
    other = synthetic_residuals(base / "other_res", episodes=5, seed=1)
    copies = {}
    for name in ("truncated", "missing_episode", "bad_manifest"):
        copies[name] = base / f"res_{name}"
        shutil.copytree(res, copies[name])
    _truncate(copies["truncated"] / "episodes" / "000003.npz")
    (copies["missing_episode"] / "episodes" / "000002.npz").unlink()
    (copies["bad_manifest"] / "manifest.json").write_text("{")
    run = base / "run"
    train_adapter(res, run, FEW, SMALL, progress=False)
    runs = {}
    for name in ("bad_weights", "bad_config", "missing_checkpoint"):
        runs[name] = base / f"run_{name}"
        shutil.copytree(run, runs[name])
    _truncate(runs["bad_weights"] / "checkpoints" / "step_0000003" / "model.safetensors")
    (runs["bad_config"] / "config.json").write_text('{"adapter": {"no_such_field": 1}}')
    latest = {"checkpoint": "step_0099999", "step": 99999}
    (runs["missing_checkpoint"] / "latest.json").write_text(json.dumps(latest))
    unfinished = base / "run_unfinished"
    long = TrainConfig(**{**FEW.__dict__, "steps": 100_000, "checkpoint_every": 50_000})
    with (
        pytest.raises(Interrupted),
        signal_when(lambda: (unfinished / "config.json").exists(), signal.SIGTERM),
    ):
        train_adapter(res, unfinished, long, SMALL, progress=False)
    afile = base / "a_file"
    afile.write_text("not a folder")
    return SimpleNamespace(
        base=base,
        res=res,
        other=other,
        run=run,
        unfinished=unfinished,
        afile=afile,
        **{f"res_{k}": v for k, v in copies.items()},
        **{f"run_{k}": v for k, v in runs.items()},
    )


@pytest.fixture(scope="session")
def rollouts(tmp_path_factory) -> SimpleNamespace:
    """Two tiny policy rollouts under shared control (hold:50, 0.3 s, 32x24 cameras; the
    operator rides along, never intervening) and an export of the first (``root``)."""
    base = tmp_path_factory.mktemp("rollouts")
    rp = base / "rp"
    argv = ["record-policy", "--policy", "hold:50", "--episodes", "2", "--limit", "0.3"]
    assert main([*argv, "--camera-size", "32x24", "--out", str(rp)]) == 0
    first, second = sorted(rp.glob("*.mcap"))
    root = base / "root"
    assert main(["export", str(first), "--out", str(root), "--include-incomplete", "--quiet"]) == 0
    return SimpleNamespace(base=base, folder=rp, first=first, second=second, root=root)
