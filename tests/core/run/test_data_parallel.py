"""Data-parallel training: the shares make up the batch, and P processes give the whole batch's
gradient, the same weights for the same seed, and a resumed run's draws."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time

import pytest
import torch

from core.errors import ConfigError, HelperProcessError
from core.run.data_parallel import Objective, helper_seed, rows_of, split_rows
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import Precision
from core.run.processes import require_processes
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer


def _squared_error(model: torch.nn.Module, batch: tuple) -> torch.Tensor:
    x, y = batch
    return ((model(x) - y) ** 2).mean()


def _masked_error(model: torch.nn.Module, batch: tuple) -> torch.Tensor:
    x, y, mask = batch
    err = ((model(x) - y) ** 2).mean(-1)
    return (err * mask).sum() / mask.sum().clamp_min(1)


def _mask_count(batch: tuple) -> float:
    return float(batch[2].sum())


def _model(dropout: float = 0.0) -> torch.nn.Module:
    torch.manual_seed(0)
    return torch.nn.Sequential(
        torch.nn.Linear(4, 32), torch.nn.GELU(), torch.nn.Dropout(dropout), torch.nn.Linear(32, 2)
    )


def _data(rows: int = 48) -> tuple[torch.Tensor, ...]:
    g = torch.Generator().manual_seed(1)
    x = torch.randn(rows, 4, generator=g)
    y = torch.stack([x[:, 0] - x[:, 1], x[:, 2] * 0.5], dim=1)
    mask = (torch.rand(rows, generator=g) > 0.3).float()
    return x, y, mask


def _fit(
    processes: int,
    objective: Objective,
    batch: tuple,
    steps: int = 4,
    dropout: float = 0.0,
    start: int = 0,
    model: torch.nn.Module | None = None,
    optimizer: torch.optim.Optimizer | None = None,
) -> tuple[torch.nn.Module, torch.optim.Optimizer, float]:
    model = model or _model(dropout)
    optimizer = optimizer or make_optimizer(model.parameters(), 1e-2, 1e-2)
    settings = LoopSettings(steps, 1.0, Precision.FLOAT32, progress=False, processes=processes)
    with InterruptGuard() as guard:
        loop = TrainLoop(settings, model, optimizer, guard)
        done, loss = loop.run(start, lambda: batch, objective)
    assert done == steps
    return model, optimizer, loss


def test_the_shares_make_up_the_batch_and_shared_values_stay_whole() -> None:
    batch = {"x": torch.arange(10.0), "names": list("abcdefghij"), "scale": torch.tensor(2.0)}
    shares = split_rows(batch, 3)
    assert [rows_of(s) for s in shares] == [3, 3, 4]
    assert torch.equal(torch.cat([s["x"] for s in shares]), batch["x"])
    assert sum((s["names"] for s in shares), []) == batch["names"]
    assert all(s["scale"] is batch["scale"] for s in shares)
    assert len(split_rows((torch.ones(2, 3),), 4)) == 2  # no empty share


def test_a_batch_without_a_tensor_or_of_an_unknown_kind_is_refused() -> None:
    with pytest.raises(ConfigError, match="no tensor"):
        split_rows({"names": ["a"]}, 2)
    with pytest.raises(ConfigError, match="cannot split a batch of str"):
        split_rows("batch", 2)


@pytest.mark.parametrize(
    ("objective", "batch"),
    [
        (Objective(_squared_error), _data()[:2]),
        (Objective(_masked_error, _mask_count), _data()),  # a mean over a masked count
        (Objective(_squared_error), _data(rows=2)[:2]),  # fewer rows than ranks: 2 on 3
    ],
    ids=["mean", "masked-mean", "uneven"],
)
def test_processes_give_the_whole_batch_gradient(objective: Objective, batch: tuple) -> None:
    one, _, loss_one = _fit(1, objective, batch)
    processes = 3 if rows_of(batch) < 3 else 2
    many, _, loss_many = _fit(processes, objective, batch)
    assert loss_many == pytest.approx(loss_one, rel=1e-5)
    for a, b in zip(one.parameters(), many.parameters(), strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)


def test_with_dropout_the_same_seed_gives_the_same_weights_and_a_resumed_run_too() -> None:
    objective, batch = Objective(_squared_error), _data()[:2]
    first, _, _ = _fit(2, objective, batch, steps=6, dropout=0.3)
    # Three steps, then three more in a new loop with new helpers: rank 0's stream goes on
    # (as a checkpoint restores it), the helpers reseed from the step. The same weights as
    # six steps at once: the run is reproducible, and so is a resumed one.
    model, optimizer, _ = _fit(2, objective, batch, steps=3, dropout=0.3)
    resumed, _, _ = _fit(2, objective, batch, steps=6, start=3, model=model, optimizer=optimizer)
    for a, b in zip(resumed.parameters(), first.parameters(), strict=True):
        assert torch.equal(a, b)
    one, _, _ = _fit(1, objective, batch, steps=6, dropout=0.3)
    pairs = zip(one.parameters(), first.parameters(), strict=True)
    assert not all(torch.equal(a, b) for a, b in pairs)
    assert len({helper_seed(0, 5, 1), helper_seed(0, 6, 1), helper_seed(0, 6, 2)}) == 3


def _fail_to_load() -> None:
    raise RuntimeError("cannot be built here")


class _Unloadable(torch.nn.Linear):
    """A model that saves but does not load (in a helper process)."""

    def __reduce_ex__(self, protocol):
        return (_fail_to_load, ())


def _dies_in_a_helper(model: torch.nn.Module, batch: tuple) -> torch.Tensor:
    if multiprocessing.parent_process() is not None:
        os._exit(3)
    return _squared_error(model, batch)


def test_a_helper_that_cannot_start_or_stops_is_one_error_not_a_wait() -> None:
    batch = _data()[:2]
    model = _Unloadable(4, 2)
    with pytest.raises(HelperProcessError, match="could not start: the model did not load"):
        _fit(2, Objective(_squared_error), batch, model=model)
    with pytest.raises(HelperProcessError, match=r"stopped at step 1 \(exit codes \[3\]"):
        _fit(2, Objective(_dies_in_a_helper), batch)


def _load_slowly() -> torch.nn.Module:
    time.sleep(60)
    return torch.nn.Linear(4, 2)


class _SlowToLoad(torch.nn.Linear):
    def __reduce_ex__(self, protocol):
        return (_load_slowly, ())


def test_a_signal_while_the_helpers_start_stops_the_loop_at_once() -> None:
    model = _SlowToLoad(4, 2)
    optimizer = make_optimizer(model.parameters(), 1e-2, 0.0)
    settings = LoopSettings(5, 1.0, Precision.FLOAT32, progress=False, processes=2)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGTERM))
    with InterruptGuard() as guard:
        timer.start()
        done, _ = TrainLoop(settings, model, optimizer, guard).run(
            0, lambda: _data()[:2], Objective(_squared_error)
        )
    assert done == 0 and guard.signum == signal.SIGTERM
    # The helper, still loading its model for a minute, was stopped rather than waited for.
    assert not [p for p in multiprocessing.active_children() if p.name.startswith("vtb-train")]


@pytest.mark.parametrize("value", [0, -1, 1.5, True])
def test_a_bad_process_count_is_refused(value) -> None:
    with pytest.raises(ConfigError, match="--processes must be a whole number"):
        require_processes(value)


def test_processes_off_the_cpu_are_refused() -> None:
    with pytest.raises(ConfigError, match="on cuda give 1"):
        require_processes(2, "cuda")
