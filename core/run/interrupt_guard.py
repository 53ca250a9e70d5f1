"""Finish the current training step on SIGINT or SIGTERM, so the loop can save and stop.

Inside ``with InterruptGuard() as guard`` the first SIGINT or SIGTERM only sets
``guard.signum``; the loop checks it between steps, saves a checkpoint of the steps done and
raises ``Interrupted`` (``vtb`` exits 130 or 143). A second signal stops at once. Outside the
main thread (where Python cannot install handlers) the guard does nothing.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType

from core.errors import Interrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class InterruptGuard:
    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, object] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:  # asked twice: stop now
            raise Interrupted(signum, "stopped at once (second signal); the last checkpoint stays")
        self.signum = signum

    def __enter__(self) -> InterruptGuard:
        if threading.current_thread() is threading.main_thread():
            for s in SIGNALS:
                self._previous[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        self._previous.clear()

    def raise_if_interrupted(self, detail: str) -> None:
        """Raise ``Interrupted`` with ``detail`` (what was kept) if a signal arrived."""
        if self.signum is not None:
            raise Interrupted(self.signum, detail)
