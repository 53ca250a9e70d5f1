"""Finish the current training step on SIGINT or SIGTERM, so the loop can save and stop.

Inside ``with InterruptGuard() as guard`` the first SIGINT or SIGTERM only sets
``guard.signum``; the loop checks it between steps, saves a checkpoint of the steps done and
raises ``Interrupted`` (``vtb`` exits 130 or 143). A second signal stops at once, unless it
comes within ``SAME_REQUEST_S`` of the first: a SIGTERM sent to a whole process group reaches
``vtb`` directly and again through ``uv run``, which forwards it, and that one request must not
cost the checkpoint. After a signal the guard keeps its handlers until that window has passed,
so an echo that arrives while the loop is already leaving is still swallowed rather than
meeting the default action, which would kill the process by the signal instead of its exit
code. Outside the main thread (where Python cannot install handlers) the guard
does nothing.
"""

from __future__ import annotations

import signal
import threading
import time
from types import FrameType

from core.errors import Interrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)
SAME_REQUEST_S = 1.0
"""s: a second signal sooner than this after the first is taken as the same request."""


class InterruptGuard:
    def __init__(self) -> None:
        self.signum: int | None = None
        self._first = 0.0
        self._previous: dict[int, object] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        now = time.monotonic()
        if self.signum is None:
            self.signum, self._first = signum, now
        elif now - self._first >= SAME_REQUEST_S:  # asked twice: stop now
            raise Interrupted(signum, "stopped at once (second signal); the last checkpoint stays")

    def __enter__(self) -> InterruptGuard:
        if threading.current_thread() is threading.main_thread():
            for s in SIGNALS:
                self._previous[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        if self.signum is not None and self._previous:
            time.sleep(max(0.0, SAME_REQUEST_S - (time.monotonic() - self._first)))
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        self._previous.clear()

    def raise_if_interrupted(self, detail: str) -> None:
        """Raise ``Interrupted`` with ``detail`` (what was kept) if a signal arrived."""
        if self.signum is not None:
            raise Interrupted(self.signum, detail)
