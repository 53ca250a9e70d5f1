"""A new export written in parts side by side, then joined by lerobot's own aggregation.

Writing one episode is serial work (decoding its JPEG frames, lerobot's image files and
statistics) followed by its video encoding, so one export keeps about one core busy. With
``workers`` W > 1 the recordings are split, in order, into W contiguous parts; each is
written to a dataset of its own by a spawned process, and ``lerobot.datasets.aggregate``
joins them into one, copying the parquet rows and concatenating the encoded videos without
encoding them again. The result holds the same episodes in the same order, with the same
columns, as a serial export (tested). The parts live in ``.ROOT.export-parts-PID`` beside
ROOT, a building folder that a later export cleans up if this one is killed.
"""

from __future__ import annotations

import multiprocessing
import shutil
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from dataset.export_leftovers import BUILDING, work_folder
from dataset.export_writer import Layout, add_episodes, close_quietly, create_dataset
from dataset.library_noise import library_noise
from dataset.sources import SourceEntry
from dataset.video_codecs import Codec

PARTS = f"{BUILDING}-parts"
"""``.ROOT.export-parts-PID``: the parts of a parallel export (a building folder)."""

MIN_PER_PART = 8
"""Episodes a part holds at least: a part's process pays its imports (about 10 s here). Six pump
episodes took 45.8 s in two parts against 42.2 s in one; fifty plug episodes 227 s in two
against 332 s (pump, in one)."""


@dataclass
class PartResult:
    """What one part added, and the lines of the files it left out."""

    added: list[tuple[SourceEntry, int]] = field(default_factory=list)
    """(entry with its index within the part, frames) per episode added."""
    skipped: list[str] = field(default_factory=list)


def split(paths: list[Path], workers: int, least: int | None = None) -> list[list[Path]]:
    """``paths`` in order, in at most ``workers`` contiguous parts of near-equal length, each
    of at least ``least`` (default :data:`MIN_PER_PART`; one part when there are too few)."""
    count = max(1, min(workers, len(paths) // (MIN_PER_PART if least is None else least)))
    size, extra = divmod(len(paths), count)
    parts, start = [], 0
    for k in range(count):
        end = start + size + (k < extra)
        parts.append(paths[start:end])
        start = end
    return parts


def _write_part(
    paths: list[Path], root: Path, repo_id: str, codec: Codec, layout: Layout, quiet: bool
) -> PartResult:
    # A spawned process inherits spawn as its default start method, and lerobot starts a
    # process per camera for each episode's encoding: spawned, each would import lerobot
    # again (about 40 s an episode here). Forked, as in a plain export, they cost nothing.
    multiprocessing.set_start_method("fork", force=True)
    result = PartResult()
    with library_noise(quiet, bars=False):
        ds = create_dataset(root, repo_id, codec, layout)
        try:
            add_episodes(
                ds,
                paths,
                layout,
                result.skipped.append,
                0,
                lambda entry, frames: result.added.append((entry, frames)),
            )
        except BaseException:
            close_quietly(ds)
            raise
        ds.finalize()
    return result


def write_in_parts(
    paths: list[Path],
    target: Path,
    root: Path,
    repo_id: str,
    codec: Codec,
    layout: Layout,
    workers: int,
    quiet: bool,
) -> list[PartResult]:
    """Write ``paths`` into a new dataset at ``target`` (the export's building folder for
    ``root``) in parts, ``workers`` at a time; returns each part's result, in order."""
    folder = work_folder(root, PARTS)
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    try:
        parts = split(paths, workers)
        roots = [folder / f"part-{k:03d}" for k in range(len(parts))]
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=len(parts), mp_context=context) as pool:
            futures = [
                pool.submit(_write_part, part, r, repo_id, codec, layout, quiet)
                for part, r in zip(parts, roots, strict=True)
            ]
            results = [f.result() for f in futures]
        kept = [r for r, res in zip(roots, results, strict=True) if res.added]
        from lerobot.datasets.aggregate import aggregate_datasets

        with library_noise(quiet, bars=False):
            if kept:
                aggregate_datasets([repo_id] * len(kept), repo_id, roots=kept, aggr_root=target)
            else:  # every file skipped: an empty dataset, as a serial export leaves
                create_dataset(target, repo_id, codec, layout).finalize()
        return results
    finally:
        shutil.rmtree(folder, ignore_errors=True)
