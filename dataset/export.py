"""MCAP recordings -> a LeRobot v3.0 dataset, with lerobot's own writer; atomic, incremental.

A new dataset is built in a temporary folder beside ROOT and moved into place only after
``finalize``; appending copies ROOT there first. An interrupted export leaves ROOT as it was;
the next export into ROOT reports and removes what it left (:mod:`dataset.export_leftovers`).
Corrupt files are skipped with a message; incomplete or failed episodes too, unless asked for.
With ``state_with_force``, ``observation.state`` also holds the wrench and the external torques
(``dataset.force_state``), the only place lerobot's stock policies read proprioception from.
A ``curation`` (``--where``, ``--exclude``) leaves recordings out by their quality metrics or
by name; each left out, with why, goes into ``meta/vtb_sources.json`` (:mod:`dataset.sources`).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from tqdm import tqdm

from core.errors import ConfigError, InputFileError, VtbError
from core.run.copy_tree import copy_tree
from dataset.export_append import require_columns, require_state_layout, stored_features
from dataset.export_leftovers import BUILDING, REPLACED, clean_leftovers, work_folder
from dataset.export_parts import split, write_in_parts
from dataset.export_writer import Layout, add_episodes, close_quietly, create_dataset, image_size
from dataset.features import (
    image_key,
)
from dataset.force_state import FORCE_STATE_NAMES, PLAIN_STATE_NAMES
from dataset.lerobot_root import require_dataset
from dataset.library_noise import library_noise
from dataset.quality.curation import Curation, curate
from dataset.sources import (
    ExcludedEntry,
    SourceEntry,
    read_excluded,
    read_sources,
    write_sources,
)
from dataset.video_codecs import CODECS, Codec
from recorder.content_digest import content_digest
from recorder.reader import episode_files, read_episode


@dataclass
class ExportReport:
    root: Path
    added: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    """One line per file left out, with the reason."""
    frames: int = 0
    excluded: list[ExcludedEntry] = field(default_factory=list)
    """The recordings the curation left out, with why (also in the provenance)."""


@dataclass(frozen=True)
class Skip:
    """A file left out of the export and why: ``FILE: reason``."""

    line: str
    unreadable: bool
    """The file could not be read (an error); else a routine choice (incomplete, failed,
    already in the dataset), which ``quiet`` does not print."""


def _already_there(path: Path, episode_id: str, digest: str | None) -> Skip:
    """A recording whose id the dataset holds: routine when it is the same content (or the
    listing has no digest to compare), said as an error when it is another recording."""
    if digest is not None and content_digest(path) != digest:
        return Skip(
            f"{path}: episode {episode_id} is already in the dataset from another recording "
            "(its content differs: other settings, a disturbance or another operator); export "
            "it into another dataset",
            True,
        )
    return Skip(f"{path}: episode {episode_id} is already in the dataset", False)


def _plan(
    files: list[Path],
    known: set[str],
    include_incomplete: bool,
    digests: dict[str, str | None] | None = None,
) -> tuple[list[Path], list[Skip], set[Path], set[Path]]:
    """The files to add, the files left out and why, which of those to add are disturbed
    demonstrations, and which are policy rollouts (shared control or shadow labels).
    ``digests``: the content digest of each episode id already in the dataset."""
    digests = digests or {}
    chosen: list[Path] = []
    skips: list[Skip] = []
    disturbed: set[Path] = set()
    shared: set[Path] = set()
    for path in files:
        try:
            ep = read_episode(path, images=False)
        except InputFileError as exc:
            skips.append(Skip(str(exc), True))
            continue
        if ep.episode_id in known:
            skips.append(_already_there(path, ep.episode_id, digests.get(ep.episode_id)))
            continue
        if not include_incomplete:
            if not ep.complete:
                skips.append(
                    Skip(f"{path}: incomplete recording (use --include-incomplete)", False)
                )
                continue
            if not (ep.outcome and ep.outcome.success_strict):
                reason = "failed episode, no strict success (use --include-incomplete)"
                skips.append(Skip(f"{path}: {reason}", False))
                continue
        known.add(ep.episode_id)
        chosen.append(path)
        if ep.header is not None and ep.header.disturbance:
            disturbed.add(path)
        if ep.policy_command is not None or ep.label is not None:
            shared.add(path)
    return chosen, skips, disturbed, shared


def _nothing_to_export(inputs: list[str | Path], skips: list[Skip]) -> VtbError:
    """One line: what was given and why none of it can be exported."""
    where = ", ".join(map(str, inputs))
    if not skips:
        return VtbError(f"no episodes to export from {where}: no *.mcap files there")
    more = f" (and {len(skips) - 1} more files skipped)" if len(skips) > 1 else ""
    return VtbError(f"no episodes to export from {where}: {skips[0].line}{more}")


def export(
    inputs: list[str | Path],
    root: str | Path,
    *,
    repo_id: str = "local/vtb",
    codec: Codec = "h264",
    include_incomplete: bool = False,
    state_with_force: bool = False,
    log: Callable[[str], None] = print,
    progress: bool = True,
    quiet: bool = False,
    workers: int | None = 1,
    curation: Curation | None = None,
) -> ExportReport:
    """Convert recordings into ``root`` (created or appended to); see the module doc. Appending
    keeps the dataset's state layout: ``state_with_force`` must match it. Every check runs
    before lerobot is imported. Without ``progress`` no bar is drawn, lerobot's own included;
    ``quiet`` logs only unreadable files and leftovers removed, and silences the libraries
    (:mod:`dataset.library_noise`). ``workers`` > 1 writes a new dataset in that many parts
    side by side (:mod:`dataset.export_parts`; None: one per core this process may use); an
    append is written in one. ``curation`` leaves recordings out (:mod:`dataset.quality.curation`);
    one that keeps none is refused before anything is written."""
    if codec not in CODECS:
        raise ConfigError(f"unknown codec {codec!r}; known: {', '.join(CODECS)}")
    root = Path(root)
    clean_leftovers(root, log)
    if root.exists() and not (root / "meta/info.json").exists():
        raise InputFileError(root, "exists but is not a LeRobot dataset")
    if root.exists():
        require_dataset(root)  # appended to whole: a damaged root is refused before any work
    state_names = FORCE_STATE_NAMES if state_with_force else PLAIN_STATE_NAMES
    features = stored_features(root) if root.exists() else {}
    if root.exists():
        require_state_layout(root, features, state_names)
    existing = read_sources(root) if root.exists() else []
    report = ExportReport(root)

    def skip(line: str, unreadable: bool = True) -> None:
        report.skipped.append(f"skip {line}")
        if unreadable or not quiet:
            log(f"skip {line}")

    files = episode_files(inputs)
    known = {e.episode_id for e in existing}
    digests = {e.episode_id: e.digest for e in existing}
    chosen, skips, disturbed, shared = _plan(files, known, include_incomplete, digests)
    if existing:
        require_columns(root, features, disturbed, shared)
    if not chosen and not (existing and files):
        raise _nothing_to_export(inputs, skips)
    if curation is not None and curation.active and chosen:
        chosen, report.excluded = curate(chosen, files, curation)
        if not chosen:
            raise VtbError(
                f"the curation keeps none of the {len(report.excluded)} episodes to export "
                f"({report.excluded[0].episode_id}: {report.excluded[0].reason})"
            )
        disturbed &= set(chosen)
        shared &= set(chosen)
    for entry in skips:
        skip(entry.line, entry.unreadable)
    for left in report.excluded:
        if not quiet:
            log(f"exclude {left.episode_id}: {left.reason}")
    if not chosen:
        if not quiet:
            log(f"{root}: nothing new to add ({len(existing)} episodes already there)")
        return report
    with library_noise(quiet, bars=progress):
        _write(
            root,
            chosen,
            existing,
            report,
            skip,
            repo_id=repo_id,
            codec=codec,
            state_names=state_names,
            state_with_force=state_with_force,
            progress=progress,
            disturbed=bool(disturbed),
            shared=bool(shared),
            workers=workers,
            quiet=quiet,
        )
    return report


def _write(
    root: Path,
    chosen: list[Path],
    existing: list[SourceEntry],
    report: ExportReport,
    skip: Callable[[str], None],
    *,
    repo_id: str,
    codec: Codec,
    state_names: tuple[str, ...],
    state_with_force: bool,
    progress: bool,
    disturbed: bool = False,
    shared: bool = False,
    workers: int | None = 1,
    quiet: bool = False,
) -> None:
    """Build the dataset in a work folder beside ``root`` and move it into place: a new one
    in parts side by side when ``workers`` > 1 (:mod:`dataset.export_parts`)."""
    from lerobot.configs.video import RGBEncoderConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from dataset.torch_threads import cores_available

    workers = cores_available() if workers is None else workers
    tmp = work_folder(root, BUILDING)
    entries = list(existing)

    def added(entry: SourceEntry, frames: int) -> None:
        entries.append(entry)
        report.added.append(entry.episode_id)
        report.frames += frames
        bar.update(1)

    ds = None
    bar = tqdm(total=len(chosen), desc="export", unit="ep", disable=not progress)
    try:
        if existing:
            copy_tree(root, tmp)
            encoder = RGBEncoderConfig(vcodec=codec)
            ds = LeRobotDataset.resume(repo_id, root=tmp, rgb_encoder=encoder, video_backend="pyav")
            size = tuple(ds.meta.features[image_key("left")]["shape"][:2])
        else:
            size = image_size(read_episode(chosen[0]))
        layout = Layout(size, state_names, state_with_force, shared, disturbed)
        if not existing and len(split(chosen, workers)) > 1:
            results = write_in_parts(chosen, tmp, root, repo_id, codec, layout, workers, quiet)
            for part in results:
                for line in part.skipped:
                    skip(line)
                for entry, frames in part.added:
                    added(replace(entry, episode_index=len(entries)), frames)
        else:
            if ds is None:
                ds = create_dataset(tmp, repo_id, codec, layout)
            add_episodes(ds, chosen, layout, skip, len(existing), added)
            ds.finalize()
        added_ids = {e.episode_id for e in entries}
        excluded = [e for e in read_excluded(root) if e.episode_id not in added_ids]
        excluded += report.excluded
        write_sources(tmp, entries, root, excluded)
        if root.exists():
            old = work_folder(root, REPLACED)
            root.rename(old)
            tmp.rename(root)
            shutil.rmtree(old)
        else:
            tmp.rename(root)
    finally:
        bar.close()
        if tmp.exists():
            if ds is not None:
                close_quietly(ds)
            shutil.rmtree(tmp, ignore_errors=True)
