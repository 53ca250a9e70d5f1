"""Whether a local viewer window can open: the one check before anything spawns a viewer.

A Rerun viewer spawned without a display exits at once, and the stream waiting for it then
blocks in native code, where neither Ctrl-C nor SIGTERM reaches Python: so a spawn is refused
before any work instead.
"""

from __future__ import annotations

import os
import sys

from core.errors import ConfigError

DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET")
"""What a Linux window system sets (X11, Wayland); another OS always has its own."""

FLUSH_TIMEOUT_S = 5.0
"""s a live stream waits for its viewer to take what was logged: a viewer that went away
never holds up the session (what was recorded is on disk either way)."""


def has_display() -> bool:
    """A window can open here: not Linux, or a display variable is set."""
    if not sys.platform.startswith("linux"):
        return True
    return any(os.environ.get(v) for v in DISPLAY_VARIABLES)


def require_display(flag: str, headless: str) -> None:
    """Refuse ``flag`` (a spawn of the viewer) on a machine without a display; ``headless``
    names what works there instead."""
    if not has_display():
        raise ConfigError(
            f"{flag}: no display here (none of {', '.join(DISPLAY_VARIABLES)} is set), so no "
            f"viewer window can open; use {headless}"
        )
