"""The ``operator`` column of an export: who drove each frame, so a dataset can mix people and
scripts."""

from __future__ import annotations

from recorder.metadata import EpisodeHeader

OPERATOR = "operator"
"""Per-frame string: ``person:DEVICE`` (keyboard, gamepad, spacemouse, replay), ``script`` (the
scripted operator), or ``policy:NAME`` (a policy drove)."""
SCRIPT = "script"


def operator_label(header: EpisodeHeader | None) -> str:
    """The ``operator`` value of a recording's frames."""
    if header is None:
        return SCRIPT
    device = header.operator.get("device")
    if device:
        return f"person:{device}"
    return SCRIPT if header.source == "teleop" else f"policy:{header.source}"
