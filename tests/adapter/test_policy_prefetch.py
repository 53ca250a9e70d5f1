"""A prefetched chunk: asked for a fixed number of ticks before the current chunk ends, from
that tick's observation, taken at the chunk's end whatever the wall clock says; the loop goes
on while the backbone thinks."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np
import pytest

from adapter.policy import CONTROL_RATE, SlowFastPolicy
from core.errors import ConfigError
from dataset.backbones.hold import HoldBackbone
from dataset.features import STATE
from teleop.robot.panda_model import ToolSpec

H = 10


@dataclass
class _Follower:
    """A follower readout whose first joint says which 30 Hz tick it is (0.001 rad a tick)."""

    time: float = 0.0
    q: np.ndarray = field(default_factory=lambda: np.zeros(9))
    qd: np.ndarray = field(default_factory=lambda: np.zeros(9))
    wrench_ext: np.ndarray = field(default_factory=lambda: np.zeros(6))

    @property
    def tau_ext(self) -> np.ndarray:
        return np.zeros(7)

    def at_tick(self, tick: int) -> _Follower:
        self.time = tick / CONTROL_RATE
        self.q[0] = 1e-3 * tick
        return self


class _Recording(HoldBackbone):
    """Hold chunks; keeps which tick each observation came from, and may wait on a gate."""

    def __init__(self, gate: threading.Event | None = None) -> None:
        super().__init__(H)
        self.ticks: list[int] = []
        self.gate = gate
        self.started = threading.Event()
        self.returned = 0

    def predict_chunk(self, observation):
        self.ticks.append(round(float(observation[STATE][0]) / 1e-3))
        if self.gate is not None and len(self.ticks) > 1:
            self.started.set()
            assert self.gate.wait(timeout=30), "the test never opened the gate"
        self.returned += 1
        return super().predict_chunk(observation)


def _policy(backbone, prefetch: int, latency: int = 0) -> SlowFastPolicy:
    return SlowFastPolicy(
        backbone,
        None,
        tool=ToolSpec(),
        visible={"x": 0.5, "y": 0.0},
        instruction="press",
        seed=0,
        prefetch_ticks=prefetch,
        latency_ticks=latency,
    )


def _commands(policy: SlowFastPolicy, ticks: int) -> list[float]:
    follower = _Follower()
    policy.reset(follower.at_tick(0))
    return [float(policy.step(follower.at_tick(t), 0.0).q_des[0]) for t in range(ticks)]


def test_the_next_chunk_comes_from_the_observation_p_ticks_before_the_end() -> None:
    backbone = _Recording()
    _commands(_policy(backbone, prefetch=3), 3 * H)
    assert backbone.ticks == [0, H - 3, 2 * H - 3]


def test_without_prefetch_each_chunk_comes_from_its_first_tick() -> None:
    backbone = _Recording()
    _commands(_policy(backbone, prefetch=0), 3 * H)
    assert backbone.ticks == [0, H, 2 * H]


def test_a_prefetched_chunk_is_taken_at_the_chunks_end_whatever_its_time() -> None:
    """A chunk that took long gives the same commands as one that came at once."""
    gate = threading.Event()
    slow, fast = _Recording(gate), _Recording()
    timer = threading.Timer(0.2, gate.set)
    timer.start()
    try:
        assert _commands(_policy(slow, prefetch=4), 3 * H) == _commands(
            _policy(fast, prefetch=4), 3 * H
        )
    finally:
        timer.cancel()


def test_the_loop_goes_on_while_the_backbone_thinks() -> None:
    gate = threading.Event()
    backbone = _Recording(gate)
    policy = _policy(backbone, prefetch=4)
    follower = _Follower()
    policy.reset(follower.at_tick(0))
    for t in range(H):  # up to the chunk's last tick: the prefetch is asked for at H - 4
        policy.step(follower.at_tick(t), 0.0)
    assert backbone.started.wait(timeout=30)
    assert backbone.ticks == [0, H - 4] and backbone.returned == 1  # still thinking
    gate.set()
    command = policy.step(follower.at_tick(H), 0.0)  # the chunk's end: it waits for it
    assert backbone.returned == 2
    assert command.q_des[0] == pytest.approx(1e-3 * (H - 4))


@pytest.mark.parametrize(("prefetch", "latency"), [(H, 0), (-1, 0), (2, 3)])
def test_a_prefetch_that_cannot_work_is_refused(prefetch, latency) -> None:
    with pytest.raises(ConfigError, match="--prefetch"):
        _policy(_Recording(), prefetch, latency)
