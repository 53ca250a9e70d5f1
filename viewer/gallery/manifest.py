"""The file that marks a folder as a gallery, so ``vtb gallery`` replaces only galleries."""

from __future__ import annotations

import json
from pathlib import Path

from core.errors import ConfigError

MANIFEST = "vtb-gallery.json"
"""Written into every gallery: what it shows and how it was made."""
KIND = "vtb-gallery"


def write_manifest(folder: Path, inputs: list[str], episodes: int, iqr: float) -> None:
    data = {"kind": KIND, "inputs": inputs, "episodes": episodes, "iqr": iqr}
    (folder / MANIFEST).write_text(json.dumps(data, indent=1) + "\n")


def is_gallery(folder: Path) -> bool:
    try:
        return json.loads((folder / MANIFEST).read_text()).get("kind") == KIND
    except (OSError, ValueError, AttributeError):
        return False


def require_gallery_target(out: Path) -> None:
    """``out`` may be written: absent, an empty folder, or a gallery made before."""
    if not out.exists():
        if not out.parent.is_dir():
            raise ConfigError(f"--out {out}: no folder {out.parent} (create it first)")
        return
    if not out.is_dir():
        raise ConfigError(f"--out {out}: is a file, not a gallery folder")
    if any(out.iterdir()) and not is_gallery(out):
        raise ConfigError(
            f"--out {out}: a folder that is not a gallery (no {MANIFEST}); "
            "choose a new or empty folder"
        )
