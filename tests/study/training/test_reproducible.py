"""Every trainer gives the same checkpoint for the same seed and data on one machine, and the
study's side-by-side training gives the same weights as training one after the other."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from safetensors.torch import load_file

from adapter.train import TrainConfig, train_adapter
from core.errors import VtbError
from core.run.run_folder import latest_checkpoint
from dataset.residuals.choices import Target
from study.methods.entry import TrainJob
from study.methods.side_by_side import slots, train_side_by_side
from study.methods.vla_touch_refiner import REFINER
from study.methods.vt_bridge import DESIRED_ADAPTER
from study.training.train_backbone import BackboneTrainConfig, train_backbone
from study.training.train_refiner import RefinerTrainConfig, train_refiner
from tests.bad_input.residual_fixture import synthetic_residuals

QUIET = dict(progress=False, log=lambda line: None)


def _same(a: Path, b: Path) -> bool:
    x, y = load_file(a), load_file(b)
    return x.keys() == y.keys() and all(torch.equal(x[k], y[k]) for k in x)


def test_the_backbone_is_the_same_twice_and_differs_with_the_seed(exported, tmp_path) -> None:
    tiny = dict(steps=4, dim_model=32, heads=2, feedforward=64)
    for name, seed in (("a", 0), ("b", 0), ("c", 1)):
        train_backbone(exported, tmp_path / name, BackboneTrainConfig(seed=seed, **tiny), **QUIET)
    weights = {n: tmp_path / n / "model.safetensors" for n in "abc"}
    assert _same(weights["a"], weights["b"])
    assert not _same(weights["a"], weights["c"])


def test_the_adapter_and_the_refiner_are_the_same_twice(tmp_path) -> None:
    res = synthetic_residuals(tmp_path / "res")
    for name in ("a1", "a2"):
        train_adapter(res, tmp_path / name, TrainConfig(steps=4, checkpoint_every=2), **QUIET)
    for name in ("r1", "r2"):
        train_refiner(res, tmp_path / name, RefinerTrainConfig(steps=4), **QUIET)
    for first, second in (("a1", "a2"), ("r1", "r2")):
        a, b = (latest_checkpoint(tmp_path / n) / "model.safetensors" for n in (first, second))
        assert _same(a, b)


def _jobs(res: Path, out: Path) -> list:
    out.mkdir()  # the task's study folder

    def job(run: str) -> TrainJob:
        return TrainJob("pump_bottle", out, out / run, res, Target.DESIRED, 1, 3, 3, None, print)

    return [(DESIRED_ADAPTER.train, job("adapter")), (REFINER.study_run.train, job("refiner"))]


def test_side_by_side_trains_what_one_after_the_other_does(tmp_path, monkeypatch) -> None:
    res = synthetic_residuals(tmp_path / "res")
    with monkeypatch.context() as env:  # one thread, as each of the side-by-side processes
        env.setenv("OMP_NUM_THREADS", "1")
        train_side_by_side(_jobs(res, tmp_path / "one"), width=1)
    train_side_by_side(_jobs(res, tmp_path / "two"), width=2)
    for run in ("adapter", "refiner"):
        a, b = (latest_checkpoint(tmp_path / w / run) / "model.safetensors" for w in ("one", "two"))
        assert _same(a, b)
    assert slots(2, cores=2) == 2 and slots(2, cores=1) == 1 and slots(1, cores=8) == 1


def test_a_failed_side_by_side_training_is_raised_with_its_message(tmp_path) -> None:
    missing = tmp_path / "no-residuals"
    with pytest.raises(VtbError, match="no-residuals"):
        train_side_by_side(_jobs(missing, tmp_path / "out"), width=2)


def test_on_two_processes_every_trainer_is_the_same_twice_and_resumes(exported, tmp_path) -> None:
    """Each trainer's model, batch and loss travel to a helper process; its run resumes."""
    res = synthetic_residuals(tmp_path / "res")
    tiny = dict(steps=4, dim_model=32, heads=2, feedforward=64, processes=2)
    for name in ("b1", "b2"):
        train_backbone(exported, tmp_path / name, BackboneTrainConfig(**tiny), **QUIET)
    assert _same(*(tmp_path / n / "model.safetensors" for n in ("b1", "b2")))
    two = dict(processes=2, checkpoint_every=2)
    train_adapter(res, tmp_path / "a1", TrainConfig(steps=4, **two), **QUIET)
    train_adapter(res, tmp_path / "a2", TrainConfig(steps=2, **two), **QUIET)
    train_adapter(res, tmp_path / "a2", TrainConfig(steps=4, **two), resume=True, **QUIET)
    a, b = (latest_checkpoint(tmp_path / n) / "model.safetensors" for n in ("a1", "a2"))
    assert _same(a, b)
    metrics = train_refiner(res, tmp_path / "r1", RefinerTrainConfig(steps=4, processes=2), **QUIET)
    assert metrics["step"] == 4 and torch.isfinite(torch.tensor(metrics["train_loss"]))
    one = tmp_path / "one"
    train_adapter(res, one, TrainConfig(steps=4, checkpoint_every=2), **QUIET)
    assert not _same(latest_checkpoint(one) / "model.safetensors",
                     latest_checkpoint(tmp_path / "a1") / "model.safetensors")  # fmt: skip
