"""The ``lerobot-edit-dataset`` command that deletes chosen episodes of an existing export.

The studio does not edit exports itself: lerobot's own tool does, into a new root (the
original stays). The recording id column survives the edit, so ``vtb export`` can still
append to the result (:mod:`dataset.sources`).
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

from core.errors import VtbError

TOOL = "lerobot-edit-dataset"


@dataclass(frozen=True)
class DeletePlan:
    root: Path
    repo_id: str
    new_root: Path
    new_repo_id: str
    episode_indices: tuple[int, ...]
    """Sorted, each an episode index of ``root``."""

    def argv(self) -> list[str]:
        return [
            TOOL,
            f"--repo_id={self.repo_id}",
            f"--root={self.root}",
            f"--new_repo_id={self.new_repo_id}",
            f"--new_root={self.new_root}",
            "--operation.type=delete_episodes",
            f"--operation.episode_indices=[{', '.join(map(str, self.episode_indices))}]",
        ]

    def command(self) -> str:
        return shlex.join(self.argv())

    def config(self):
        """The same edit as lerobot's ``EditDatasetConfig`` (for its ``edit_dataset``)."""
        from lerobot.scripts.lerobot_edit_dataset import DeleteEpisodesConfig, EditDatasetConfig

        return EditDatasetConfig(
            operation=DeleteEpisodesConfig(episode_indices=list(self.episode_indices)),
            repo_id=self.repo_id,
            root=str(self.root),
            new_repo_id=self.new_repo_id,
            new_root=str(self.new_root),
        )


def delete_plan(
    root: str | Path,
    indices: list[int],
    total: int,
    repo_id: str = "local/vtb",
    new_root: str | Path | None = None,
) -> DeletePlan:
    """The edit deleting ``indices`` of the ``total`` episodes of ``root``; refused when it
    deletes none or every one (lerobot cannot write an empty dataset)."""
    root = Path(root)
    chosen = tuple(sorted(set(indices)))
    if not chosen:
        raise VtbError(f"{root}: no episode to delete (none flagged or left out)")
    if len(chosen) >= total:
        raise VtbError(f"{root}: the filter keeps no episode (all {total} would be deleted)")
    target = Path(new_root) if new_root is not None else root.with_name(root.name + "_curated")
    return DeletePlan(root, repo_id, target, f"{repo_id}_curated", chosen)
