"""The refiner's training: a run killed after a checkpoint and resumed ends bitwise as one
never stopped (the same batches, the same weights)."""

from __future__ import annotations

import pytest
import torch
from safetensors.torch import load_file

from core.run.run_folder import latest_checkpoint
from study.training.refiner import RefinerConfig
from study.training.train_refiner import RefinerTrainConfig, train_refiner
from tests.bad_input.residual_fixture import synthetic_residuals

SMALL = RefinerConfig(channels=16, cond_dim=16)


class _Killed(BaseException):
    """The process gone without a signal handler running (SIGKILL, a power cut)."""


def test_a_run_killed_and_resumed_ends_bitwise_as_one_never_stopped(tmp_path) -> None:
    res = synthetic_residuals(tmp_path / "res")
    cfg = RefinerTrainConfig(steps=12, batch_size=8, checkpoint_every=5)
    quiet = dict(progress=False, log=lambda line: None)
    straight = train_refiner(res, tmp_path / "a", cfg, SMALL, **quiet)

    def die(line: str) -> None:  # right after the checkpoint of step 5 is in place
        if "step 5 of 12" in line:
            raise _Killed

    with pytest.raises(_Killed):
        train_refiner(res, tmp_path / "b", cfg, SMALL, progress=False, log=die)
    resumed = train_refiner(res, tmp_path / "b", cfg, SMALL, resume=True, **quiet)
    assert resumed == straight
    a = load_file(latest_checkpoint(tmp_path / "a") / "model.safetensors")
    b = load_file(latest_checkpoint(tmp_path / "b") / "model.safetensors")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
