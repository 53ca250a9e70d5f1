"""``vtb gallery``'s work: inspect the episodes, write thumbnails, sparklines and the page.

The gallery is built in a folder beside ``out`` and moved into place at the end, so a failed
run leaves ``out`` as it was; ``out`` is replaced only when it is a gallery (its manifest).
"""

from __future__ import annotations

import shlex
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from core.partial import partial_path
from dataset.quality.inspection import Inspection, inspect_signals, read_signals
from dataset.quality.outliers import DEFAULT_IQR, require_iqr
from dataset.quality.signals import EpisodeSignals, SourceKind
from viewer.gallery.manifest import require_gallery_target, write_manifest
from viewer.gallery.page import ASSETS, Card, page_html
from viewer.gallery.sparkline import sparkline
from viewer.gallery.thumbnails import ExportFrames, recording_frame, small_jpeg

PAGE = "index.html"
RRD = "rrd"
"""Sub-folder of the .rrd files written with ``rrd``."""


@dataclass(frozen=True)
class GalleryReport:
    page: Path
    cards: int
    thumbnails: int
    rrd_files: int


def _view_command(s: EpisodeSignals, rrd: str | None) -> str:
    if rrd is not None:
        return f"uv run rerun {shlex.quote(rrd)}"
    if s.source is SourceKind.EXPORT:
        out = f"{s.episode_id}.rrd"
        return (
            f"uv run vtb view --dataset {shlex.quote(s.file)} --episode {s.index} --save {out}"
            f" && uv run rerun {out}"
        )
    out = f"{s.episode_id}.rrd"
    return f"uv run vtb view {shlex.quote(s.file)} --save {out} && uv run rerun {out}"


def _write_rrd(s: EpisodeSignals, folder: Path) -> str:
    target = folder / RRD / f"{s.episode_id}.rrd"
    target.parent.mkdir(exist_ok=True)
    if s.source is SourceKind.EXPORT:
        from viewer.dataset_view import save_dataset_view

        save_dataset_view(s.file, s.index, target)
    else:
        from recorder.reader import read_episode
        from viewer.view import save_view

        save_view([read_episode(s.file)], target)
    return f"{RRD}/{target.name}"


def _cards(
    signals: list[EpisodeSignals], inspection: Inspection, folder: Path, rrd: bool, log
) -> tuple[list[Card], int, int]:
    thumbs = folder / ASSETS
    thumbs.mkdir()
    frames = None
    cards, n_thumbs, n_rrd = [], 0, 0
    for s, e in zip(signals, inspection.episodes, strict=True):
        t = e.metrics.peak_offset_time
        if s.source is SourceKind.EXPORT:
            frames = frames or ExportFrames(Path(s.file))
            rgb = frames.frame(s.index, t)
        else:
            rgb = recording_frame(Path(s.file), t)
        thumb = None
        if rgb is not None:
            name = f"{ASSETS}/{s.episode_id}.jpg"
            (folder / name).write_bytes(small_jpeg(rgb))
            thumb, n_thumbs = name, n_thumbs + 1
        link = _write_rrd(s, folder) if rrd else None
        n_rrd += link is not None
        cards.append(
            Card(
                episode=e,
                thumbnail=thumb,
                force_svg=sparkline(s.push, "z force, N", color="#c53030"),
                offset_svg=sparkline(s.z_offset, "z offset, m", color="#2b6cb0"),
                rrd=link,
                command=_view_command(s, link),
            )
        )
        log(f"card {len(cards)}/{len(signals)}: {s.episode_id}")
    return cards, n_thumbs, n_rrd


def build_gallery(
    inputs: list[str | Path],
    out: str | Path,
    *,
    iqr: float = DEFAULT_IQR,
    rrd: bool = False,
    include_incomplete: bool = False,
    title: str = "",
    log: Callable[[str], None] = lambda line: None,
) -> GalleryReport:
    """Write the gallery of the episodes under ``inputs`` (recordings or one export) to
    ``out``; every check runs before anything is written."""
    out = Path(out)
    require_iqr(iqr)
    require_gallery_target(out)
    signals = read_signals(inputs, include_incomplete)
    inspection = inspect_signals(signals, iqr)
    work = partial_path(out)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir()
    try:
        cards, n_thumbs, n_rrd = _cards(signals, inspection, work, rrd, log)
        flagged = sum(bool(e.flags) for e in inspection.episodes)
        summary = f"{len(cards)} episodes, {flagged} flagged (IQR k = {iqr:g})"
        name = title or ", ".join(str(p) for p in inputs)
        (work / PAGE).write_text(page_html(f"vtb gallery: {name}", cards, summary))
        write_manifest(work, [str(p) for p in inputs], len(cards), iqr)
        old = out.with_name(out.name + ".replaced")
        if out.exists():
            shutil.rmtree(old, ignore_errors=True)
            out.rename(old)
        work.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return GalleryReport(out / PAGE, len(cards), n_thumbs, n_rrd)
