"""The shared training loop: deterministic, in the precision asked, stopping between steps."""

from __future__ import annotations

import signal

import pytest
import torch

from core.errors import ConfigError
from core.run.data_parallel import Objective
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import Precision
from core.run.train_loop import LoopSettings, TrainLoop, autocast, make_optimizer


def _fit(precision: Precision, steps: int = 30, seed: int = 0) -> tuple[torch.nn.Module, float]:
    torch.manual_seed(seed)
    model = torch.nn.Sequential(torch.nn.Linear(4, 16), torch.nn.GELU(), torch.nn.Linear(16, 2))
    x = torch.randn(64, 4)
    y = torch.stack([x[:, 0] - x[:, 1], x[:, 2] * 0.5], dim=1)
    optimizer = make_optimizer(model.parameters(), 1e-2, 0.0)
    settings = LoopSettings(steps, 1.0, precision, progress=False)
    with InterruptGuard() as guard:
        loop = TrainLoop(settings, model, optimizer, guard)
        objective = Objective(lambda m, batch: ((m(batch[0]) - batch[1]) ** 2).mean())
        done, loss = loop.run(0, lambda: (x, y), objective)
    assert done == steps
    return model, loss


@pytest.mark.parametrize("precision", list(Precision))
def test_the_same_seed_gives_the_same_weights_and_the_loss_falls(precision) -> None:
    first, loss = _fit(precision)
    second, _ = _fit(precision)
    for a, b in zip(first.parameters(), second.parameters(), strict=True):
        assert torch.equal(a, b) and a.dtype == torch.float32
    _, start = _fit(precision, steps=1)
    assert loss < 0.5 * start


def test_bfloat16_computes_the_loss_in_bfloat16_and_float32_does_not() -> None:
    layer = torch.nn.Linear(8, 8)
    with autocast(Precision.BFLOAT16):
        assert layer(torch.randn(2, 8)).dtype == torch.bfloat16
    with autocast(Precision.FLOAT32):
        assert layer(torch.randn(2, 8)).dtype == torch.float32


def test_an_unknown_precision_is_refused_listing_the_known() -> None:
    with pytest.raises(ConfigError, match="float16.*known: float32, bfloat16"):
        Precision.parse("float16")


def test_a_signal_stops_the_loop_after_the_step_under_way() -> None:
    model = torch.nn.Linear(2, 1)
    optimizer = make_optimizer(model.parameters(), 1e-3, 0.0)
    seen: list[int] = []

    def after(step: int, loss: float) -> None:
        seen.append(step)
        if step == 3:
            signal.raise_signal(signal.SIGTERM)

    with InterruptGuard() as guard:
        loop = TrainLoop(LoopSettings(100, 1.0, progress=False), model, optimizer, guard)
        objective = Objective(lambda m, batch: m(batch).sum())
        done, _ = loop.run(0, lambda: torch.ones(1, 2), objective, after)
    assert done == 3 and seen == [1, 2, 3] and guard.signum == signal.SIGTERM
