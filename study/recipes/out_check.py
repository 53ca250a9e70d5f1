"""A recipes folder is given whole: an ``--out`` inside one of its cells would start a second
pool and results table inside the first one's, mixing two runs' entries."""

from __future__ import annotations

from pathlib import Path

from core.errors import ConfigError
from study.recipes.recipe import RESULTS

POOL = "pool"
"""Sub-folder of a recipes folder holding the recorded demonstrations, by kind and task."""


def is_recipes_folder(folder: Path) -> bool:
    """A folder ``vtb recipe`` wrote: its pool and its results."""
    return (folder / POOL).is_dir() and (folder / RESULTS).is_dir()


def require_outside_recipe_cells(flag: str, out: Path) -> None:
    """Refuse an ``out`` below a recipes folder (in a cell, the pool or the results)."""
    for above in Path(out).resolve().parents:
        if is_recipes_folder(above):
            raise ConfigError(
                f"{flag} {out}: inside the recipes folder {above} (its pool, results or a "
                f"recipe's cell); give {above} itself to add a recipe, or a folder outside it"
            )
