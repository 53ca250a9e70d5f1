"""The keyboard's key map: printed at the start and shown in ``vtb teleop --help``."""

from __future__ import annotations

from dataclasses import dataclass

from teleop.devices.base import EpisodeEvent


@dataclass(frozen=True)
class KeyAction:
    """A key's effect: a velocity axis and direction, the grip, or an episode event."""

    label: str
    axis: int | None = None
    """0..5 of the 6-D velocity (vx vy vz wx wy wz), or None."""
    sign: float = 1.0
    grip: bool = False
    event: EpisodeEvent | None = None


# Escape sequences the terminal sends, by name (xterm and tmux agree on these).
ESCAPES = {
    "\x1b[A": "up",
    "\x1b[B": "down",
    "\x1b[C": "right",
    "\x1b[D": "left",
    "\x1bOA": "up",
    "\x1bOB": "down",
    "\x1bOC": "right",
    "\x1bOD": "left",
}

KEYS: dict[str, KeyAction] = {
    "w": KeyAction("hand +x (away)", axis=0, sign=1.0),
    "s": KeyAction("hand -x (towards you)", axis=0, sign=-1.0),
    "a": KeyAction("hand +y (left)", axis=1, sign=1.0),
    "d": KeyAction("hand -y (right)", axis=1, sign=-1.0),
    "e": KeyAction("hand up (+z)", axis=2, sign=1.0),
    "x": KeyAction("hand down (-z): press", axis=2, sign=-1.0),
    "up": KeyAction("hand up (+z)", axis=2, sign=1.0),
    "down": KeyAction("hand down (-z): press", axis=2, sign=-1.0),
    "i": KeyAction("tilt +x", axis=3, sign=1.0),
    "k": KeyAction("tilt -x", axis=3, sign=-1.0),
    "j": KeyAction("tilt +y", axis=4, sign=1.0),
    "l": KeyAction("tilt -y", axis=4, sign=-1.0),
    "u": KeyAction("twist +z", axis=5, sign=1.0),
    "o": KeyAction("twist -z", axis=5, sign=-1.0),
    "g": KeyAction("grip (close the gripper while repeating)", grip=True),
    "right": KeyAction("keep the episode, start the next", event=EpisodeEvent.KEEP),
    "n": KeyAction("keep the episode, start the next", event=EpisodeEvent.KEEP),
    "left": KeyAction(
        "discard the episode, record the same seed again", event=EpisodeEvent.DISCARD
    ),
    "r": KeyAction("discard the episode, record the same seed again", event=EpisodeEvent.DISCARD),
    "esc": KeyAction("keep the episode and stop", event=EpisodeEvent.STOP),
    "q": KeyAction("keep the episode and stop", event=EpisodeEvent.STOP),
}


def key_map_text() -> str:
    """The key map, one key a line (keys sharing an action on one line)."""
    by_label: dict[str, list[str]] = {}
    for key, action in KEYS.items():
        by_label.setdefault(action.label, []).append(key)
    lines = [f"  {' / '.join(keys):<12} {label}" for label, keys in by_label.items()]
    lines.append("  Shift+key    the same movement, slow (a fifth of the speed), to aim")
    lines.append("  Ctrl-C       stop; what was recorded stays as .partial (vtb recover)")
    return "keys (hold to repeat; the command decays when the key stops repeating):\n" + "\n".join(
        lines
    )


def status_keys() -> str:
    """The short key reminder of the status line."""
    return "wasd/ex move (Shift: slow), n keep, r redo, q stop"
