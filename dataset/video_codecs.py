"""The video codecs an export may encode with, apart from the export (lerobot, the recorder)
so that the command line lists them without loading it."""

from __future__ import annotations

Codec = str
CODECS: tuple[Codec, ...] = ("h264", "libsvtav1")
