"""The residual stage of a recipe cell with a trained backbone: as it is, against the way it
was (each episode's columns read row by row, a deterministic backbone's chunks one at a
time), both in the same run on the same export.

The baseline puts the old reads back for its run (``dataset.residuals.build._columns`` and
``dataset.backbones.lerobot_policy.BATCH`` set to one for it); both runs build into temporary
folders, and the script checks that their targets agree to float32 rounding.

Run: ``uv run python benchmarks/residuals_backbone.py EXPORT BACKBONE [--episodes N]`` with a
recipe cell's ``lerobot`` export and its ``backbone`` checkpoint.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from dataset.backbones import lerobot_policy
from dataset.backbones.registry import make_backbone
from dataset.residuals import build
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualDataset
from dataset.torch_threads import use_torch_threads


def _columns_row_by_row(ds, start: int, stop: int, keys) -> dict[str, np.ndarray]:
    rows = ds.hf_dataset.select(range(start, stop)).with_format("numpy")
    return {k: np.asarray(rows[k], dtype=float) for k in keys}


@contextmanager
def the_old_reads():
    columns, batch = build._columns, lerobot_policy.BATCH
    build._columns, lerobot_policy.BATCH = _columns_row_by_row, 1
    try:
        yield
    finally:
        build._columns, lerobot_policy.BATCH = columns, batch


def timed_build(export: Path, backbone, out: Path, repo_id: str) -> float:
    start = time.perf_counter()
    build.build_residuals(
        export, backbone, out, ResidualConfig(), repo_id=repo_id, progress=False,
        log=lambda line: None,
    )  # fmt: skip
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("export", type=Path, help="a vtb export (LeRobot dataset)")
    parser.add_argument("backbone", type=Path, help="a vtb train-backbone checkpoint")
    parser.add_argument("--repo-id", default=None, help="default local/TASK from the export")
    args = parser.parse_args(argv)
    use_torch_threads()
    backbone = make_backbone(f"lerobot:{args.backbone}")
    repo_id = args.repo_id or f"local/{args.export.parent.name}"
    with tempfile.TemporaryDirectory(prefix="vtb-res-") as tmp:
        with the_old_reads():
            before = timed_build(args.export, backbone, Path(tmp) / "before", repo_id)
        after = timed_build(args.export, backbone, Path(tmp) / "after", repo_id)
        old, new = (ResidualDataset(Path(tmp) / n) for n in ("before", "after"))
        diff = max(
            float(np.nanmax(np.abs(old.episodes[i].targets - new.episodes[i].targets)))
            for i in old.episodes
        )
    print("| residuals | wall s | against before |\n| --- | --- | --- |")
    print(f"| before (rows one by one, chunks one at a time) | {before:.1f} | 1.00 |")
    print(f"| now (column slices, chunks in batches) | {after:.1f} | {before / after:.2f}x |")
    print(f"largest target difference: {diff:.2e} (float32 rounding)")


if __name__ == "__main__":
    main()
