"""The interrupt guard: a signal lets the loop finish its step, the same request delivered twice
is still one, and a second request later stops at once."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from core.errors import Interrupted
from core.run import interrupt_guard
from core.run.interrupt_guard import InterruptGuard


def test_one_request_delivered_twice_is_one() -> None:
    with InterruptGuard() as guard:
        signal.raise_signal(signal.SIGTERM)  # directly, and again through ``uv run``
        signal.raise_signal(signal.SIGTERM)
        assert guard.signum == signal.SIGTERM
        with pytest.raises(Interrupted) as stop:
            guard.raise_if_interrupted("checkpoint kept")
    assert stop.value.exit_code == 143 and "checkpoint kept" in str(stop.value)


def test_a_second_request_later_stops_at_once(monkeypatch) -> None:
    monkeypatch.setattr(interrupt_guard, "SAME_REQUEST_S", 0.0)
    with InterruptGuard() as guard:
        signal.raise_signal(signal.SIGINT)
        with pytest.raises(Interrupted, match="at once"):
            signal.raise_signal(signal.SIGINT)
    assert guard.signum == signal.SIGINT


def test_the_handlers_are_restored() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with InterruptGuard():
        assert signal.getsignal(signal.SIGTERM) is not before
    assert signal.getsignal(signal.SIGTERM) is before


def test_an_echo_after_the_loop_has_left_is_still_swallowed(monkeypatch) -> None:
    """The forwarded copy may arrive after the checkpoint is written and the guard is leaving;
    it must not reach the handler underneath (by default, death by the signal)."""
    seen: list[int] = []
    monkeypatch.setattr(interrupt_guard, "SAME_REQUEST_S", 0.3)
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: seen.append(signum))
    try:
        with InterruptGuard() as guard:
            signal.raise_signal(signal.SIGTERM)
            threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGTERM)).start()
        time.sleep(0.2)  # long enough for the echo to have landed either way
        assert guard.signum == signal.SIGTERM and seen == []
    finally:
        signal.signal(signal.SIGTERM, previous)
