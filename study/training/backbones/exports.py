"""Several exports as one training set: a multi-task policy's data (``vtb pretrain-backbone``).

The exports of the paper's four tasks share their schema's core (the joint state, the two
cameras, the action), but not its meaning everywhere nor its extras: the visible scene state
(``observation.environment_state``) is each task's own object (the bottle's, the socket's, the
board's, the switch's position: the same two columns, another object), an export of disturbed
demonstrations adds ``disturbance``, one of shared control ``policy_command`` and
``intervening``, and a plugin task may differ further. A multi-task policy therefore reads only
what its type reads (``BackbonePolicy.inputs``), which with the action must be in every export
with the same shape and names: for SmolVLA the two cameras and the joint state. The scene is
seen through the cameras, as a VLA sees it, and the instruction (each export's episodes carry
their task string) says which task it is; no union of scene states padded with a mask is
built, as no policy here reads both a scene state and the instruction. The normalisation
statistics are the exports' pooled ones (lerobot's ``aggregate_stats``) over the features
every export has with the same shape.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from pathlib import Path

import numpy as np

from core.errors import ConfigError, InputFileError
from dataset.lerobot_root import open_dataset


def open_exports(roots: Sequence[Path], repo_id: str) -> list:
    """The ``LeRobotDataset`` of each root; a root given twice is refused."""
    seen: dict[Path, Path] = {}
    for root in roots:
        key = Path(root).resolve()
        if key in seen:
            raise ConfigError(f"{root}: given twice (as {seen[key]})")
        seen[key] = Path(root)
    return [open_dataset(root, repo_id) for root in roots]


def require_shared(roots: Sequence[Path], datasets: Sequence, keys: Collection[str]) -> None:
    """Every export has each of ``keys`` as the first has it (a camera: present; any other
    feature: the same shape and names), or one error naming the export, the feature and both
    shapes."""
    first = datasets[0].meta.features
    for root, ds in zip(roots[1:], datasets[1:], strict=True):
        features = ds.meta.features
        for key in keys:
            if key not in features:
                raise InputFileError(root, f"no {key}, which {roots[0]} has and the policy reads")
            if first[key]["dtype"] in ("video", "image"):
                continue
            mine, theirs = _shape_and_names(features[key]), _shape_and_names(first[key])
            if mine != theirs:
                raise InputFileError(
                    root,
                    f"{key} is {_describe(mine)} but {roots[0]}'s is {_describe(theirs)}; a "
                    "multi-task policy reads only what every export shares",
                )


def pooled_stats(datasets: Sequence) -> dict:
    """The exports' statistics pooled (one export's as they are) over the features every
    export has with the same shape."""
    if len(datasets) == 1:
        return datasets[0].meta.stats
    from lerobot.datasets.compute_stats import aggregate_stats

    def shape(ds, key: str) -> tuple:
        return tuple(np.asarray(ds.meta.stats[key]["mean"]).shape)

    first = datasets[0]
    shared = set(first.meta.stats)
    for ds in datasets[1:]:
        shared = {k for k in shared if k in ds.meta.stats and shape(ds, k) == shape(first, k)}
    return aggregate_stats([{k: ds.meta.stats[k] for k in sorted(shared)} for ds in datasets])


def _shape_and_names(feature: dict) -> tuple[tuple[int, ...], tuple[str, ...] | None]:
    names = feature.get("names")
    if isinstance(names, dict):  # lerobot's {"axes": [...]} form
        names = [n for part in names.values() for n in part]
    words = isinstance(names, list) and all(isinstance(n, str) for n in names)
    return tuple(feature["shape"]), tuple(names) if words else None


def _describe(shape_and_names: tuple) -> str:
    shape, names = shape_and_names
    if names is None:
        return f"shape {shape}"
    shown = ", ".join(names[:3]) + (", ..." if len(names) > 3 else "")
    return f"shape {shape} ({shown})"
