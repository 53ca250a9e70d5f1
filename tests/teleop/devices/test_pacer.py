"""The wall-clock pacer's logic on a fake clock (the real error: benchmarks/pacing.py)."""

from __future__ import annotations

import pytest

from teleop.devices.pacer import WallClockPacer


class FakeTime:
    def __init__(self) -> None:
        self.now = 0.0
        self.slept = 0.0

    def clock(self) -> float:
        return self.now

    def sleep(self, s: float) -> None:
        assert s > 0
        self.slept += s
        self.now += s


def test_a_fast_loop_is_held_to_the_wall_clock():
    t = FakeTime()
    pacer = WallClockPacer(clock=t.clock, sleep=t.sleep)
    pacer.start()
    for k in range(1, 301):  # 10 s of 30 Hz samples, each computed in 5 ms
        t.now += 0.005
        pacer.wait(k / 30.0)
    assert t.now == pytest.approx(10.0)
    assert pacer.overruns == 0
    assert abs(pacer.error) < 1e-9


def test_a_late_sample_is_an_overrun_and_the_schedule_moves_on():
    t = FakeTime()
    pacer = WallClockPacer(clock=t.clock, sleep=t.sleep)
    pacer.start()
    pacer.wait(1 / 30)
    t.now += 0.5  # a stall
    pacer.wait(2 / 30)
    assert pacer.overruns == 1
    before = t.now
    pacer.wait(3 / 30)  # no rush to catch up: one period after the late sample
    assert t.now - before == pytest.approx(1 / 30)
    assert pacer.lost == pytest.approx(0.5 - 1 / 30)
    assert pacer.error > 0.0
