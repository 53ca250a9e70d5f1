"""Several residual sets trained on at once (demonstrations plus corrections).

The sets must agree on what a sample means: the same backbone, target, space, action and
force names, horizon and window. Their episodes are numbered one after another (the first
set's, then the next's); the statistics (normalisation, residual bound) are recomputed over
all of them, so no set's scale is imposed on the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from core.errors import ConfigError
from dataset.residuals.build import residual_stats
from dataset.residuals.store import MANIFEST, ResidualEpisode, ResidualSets, check_residual_set

SAME = ("backbone", "target", "space", "action_names", "force_names")
"""Manifest entries every set must share."""
SAME_CONFIG = ("horizon", "window")


def open_residual_sets(roots: Sequence[str | Path]) -> ResidualSets:
    """Check every set whole and their compatibility; one set is returned as it is."""
    paths = tuple(Path(r) for r in roots)
    if not paths:
        raise ConfigError("no residual set given")
    seen: dict[Path, Path] = {}
    for p in paths:
        other = seen.setdefault(p.resolve(), p)
        if other is not p:
            raise ConfigError(
                f"residual set {p} given twice (also as {other}): its samples would count twice"
            )
    checked = [check_residual_set(p) for p in paths]
    first, first_stats = checked[0]
    for path, (manifest, _) in zip(paths[1:], checked[1:], strict=True):
        for key in SAME:
            if manifest.get(key) != first.get(key):
                raise ConfigError(
                    f"{path / MANIFEST}: {key} {manifest.get(key)!r} differs from "
                    f"{paths[0]}'s {first.get(key)!r}: these residual sets cannot be mixed"
                )
        for key in SAME_CONFIG:
            if manifest["config"].get(key) != first["config"].get(key):
                raise ConfigError(
                    f"{path / MANIFEST}: {key} {manifest['config'].get(key)} differs from "
                    f"{paths[0]}'s {first['config'].get(key)}"
                )
    files = tuple(
        p / "episodes" / f"{i:06d}.npz"
        for p, (m, _) in zip(paths, checked, strict=True)
        for i in range(int(m["counts"]["episodes"]))
    )
    if len(paths) == 1:
        return ResidualSets(paths, first, first_stats, files)
    stats = residual_stats([ResidualEpisode.load(f) for f in files])
    counts = {key: sum(int(m["counts"].get(key, 0)) for m, _ in checked) for key in first["counts"]}
    manifest = {
        **first,
        "source": [m["source"] for m, _ in checked],
        "tasks": sorted({t for m, _ in checked for t in m.get("tasks", [])}),
        "counts": counts,
        "sets": [str(p) for p in paths],
    }
    return ResidualSets(paths, manifest, stats, files)
