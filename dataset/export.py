"""MCAP recordings -> a LeRobot v3.0 dataset, with lerobot's own writer; atomic, incremental.

A new dataset is built in a temporary folder beside ROOT and moved into place only after
``finalize``; appending copies ROOT there first. An interrupted export leaves ROOT as it was;
the next export into ROOT reports and removes what it left (:mod:`dataset.export_leftovers`).
Corrupt files are skipped with a message; incomplete or failed episodes too, unless asked for.
With ``state_with_force``, ``observation.state`` also holds the wrench and the external torques
(``dataset.force_state``), the only place lerobot's stock policies read proprioception from.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from core.errors import ConfigError, InputFileError, VtbError
from core.run.copy_tree import copy_tree
from dataset.export_append import require_columns, require_state_layout, stored_features
from dataset.export_leftovers import BUILDING, REPLACED, clean_leftovers, work_folder
from dataset.features import (
    ACTION,
    CAMERAS,
    DISTURBANCE,
    EFFORT,
    FPS,
    INTERVENING,
    POLICY_COMMAND,
    RECORDING_ID,
    ROBOT_TYPE,
    SHARED_KEYS,
    STATE,
    WRENCH,
    EpisodeFrames,
    decode_jpeg,
    episode_frames,
    image_key,
    lerobot_features,
)
from dataset.force_state import FORCE_STATE_NAMES, PLAIN_STATE_NAMES, state_with_force
from dataset.lerobot_root import require_dataset
from dataset.library_noise import library_noise
from dataset.operator_column import OPERATOR, operator_label
from dataset.sources import SourceEntry, read_sources, write_sources
from dataset.video_codecs import CODECS, Codec
from recorder.reader import episode_files, read_episode
from recorder.recorded_episode import RecordedEpisode


@dataclass
class ExportReport:
    root: Path
    added: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    """One line per file left out, with the reason."""
    frames: int = 0


def _image_size(episode: RecordedEpisode) -> tuple[int, int]:
    if set(episode.images) != set(CAMERAS):
        raise InputFileError(
            episode.path, f"needs both cameras {CAMERAS}, has {sorted(episode.images)}"
        )
    h, w = decode_jpeg(episode.images["left"][0]).shape[:2]
    return h, w


def _frames(episode: RecordedEpisode, with_force: bool) -> EpisodeFrames:
    frames = episode_frames(episode)
    if not with_force:
        return frames
    v = frames.values
    return EpisodeFrames(
        {**v, STATE: state_with_force(v[STATE], v[WRENCH], v[EFFORT])}, frames.task
    )


def _shared_columns(frames: EpisodeFrames, features: set[str]) -> EpisodeFrames:
    """Match the dataset's columns: a dataset created without the shared-control columns
    drops them; one created with them gives an episode without them (a demonstration, the
    operator driving alone) its action as the policy command and intervening 0."""
    v = dict(frames.values)
    if POLICY_COMMAND not in features:
        for key in SHARED_KEYS:
            v.pop(key, None)
    elif POLICY_COMMAND not in v:
        v[POLICY_COMMAND] = v[ACTION].copy()
        v[INTERVENING] = v[ACTION][:, :1] * 0.0
    if DISTURBANCE in features and DISTURBANCE not in v:  # an undisturbed episode
        v[DISTURBANCE] = np.zeros((len(v[ACTION]), 3), np.float32)
    return EpisodeFrames(v, frames.task)


@dataclass(frozen=True)
class Skip:
    """A file left out of the export and why: ``FILE: reason``."""

    line: str
    unreadable: bool
    """The file could not be read (an error); else a routine choice (incomplete, failed,
    already in the dataset), which ``quiet`` does not print."""


def _plan(
    files: list[Path], known: set[str], include_incomplete: bool
) -> tuple[list[Path], list[Skip], set[Path], set[Path]]:
    """The files to add, the files left out and why, which of those to add are disturbed
    demonstrations, and which are policy rollouts (shared control or shadow labels)."""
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
            skips.append(Skip(f"{path}: episode {ep.episode_id} is already in the dataset", False))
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
) -> ExportReport:
    """Convert recordings into ``root`` (created or appended to); see the module doc. Appending
    keeps the dataset's state layout: ``state_with_force`` must match it. Every check runs
    before lerobot is imported. Without ``progress`` no bar is drawn, lerobot's own included;
    ``quiet`` logs only unreadable files and leftovers removed, and silences the libraries
    (:mod:`dataset.library_noise`)."""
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
    chosen, skips, disturbed, shared = _plan(files, known, include_incomplete)
    if existing:
        require_columns(root, features, disturbed, shared)
    if not chosen and not (existing and files):
        raise _nothing_to_export(inputs, skips)
    for entry in skips:
        skip(entry.line, entry.unreadable)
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
) -> None:
    """Build the dataset in a work folder beside ``root`` and move it into place."""
    from lerobot.configs.video import RGBEncoderConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    tmp = work_folder(root, BUILDING)
    encoder = RGBEncoderConfig(vcodec=codec)
    ds = None
    try:
        if existing:
            copy_tree(root, tmp)
            ds = LeRobotDataset.resume(repo_id, root=tmp, rgb_encoder=encoder, video_backend="pyav")
            size = tuple(ds.meta.features[image_key("left")]["shape"][:2])
        else:
            first = read_episode(chosen[0])
            size = _image_size(first)
            ds = LeRobotDataset.create(
                repo_id,
                FPS,
                lerobot_features(
                    *size,
                    state_names,
                    shared=shared,
                    disturbed=disturbed,
                ),
                root=tmp,
                robot_type=ROBOT_TYPE,
                use_videos=True,
                rgb_encoder=encoder,
                video_backend="pyav",
            )
        entries = list(existing)
        index = len(existing)
        bar = tqdm(total=len(chosen), desc="export", unit="ep", disable=not progress)
        for path in chosen:
            ep = read_episode(path)
            if _image_size(ep) != size:
                skip(f"{path}: camera size {_image_size(ep)} differs from {size}")
                continue
            frames = _shared_columns(_frames(ep, state_with_force), set(ds.meta.features))
            for i in range(len(ep)):
                frame: dict = frames.frame(i)
                for cam in CAMERAS:
                    frame[image_key(cam)] = decode_jpeg(ep.images[cam][i])
                frame["task"] = frames.task
                if RECORDING_ID in ds.meta.features:  # absent in exports older than the column
                    frame[RECORDING_ID] = ep.episode_id
                if OPERATOR in ds.meta.features:
                    frame[OPERATOR] = operator_label(ep.header)
                ds.add_frame(frame)
            ds.save_episode()
            entries.append(
                SourceEntry(
                    index,
                    ep.episode_id,
                    str(path),
                    ep.complete,
                    ep.outcome.success_strict if ep.outcome else None,
                )
            )
            index += 1
            report.added.append(ep.episode_id)
            report.frames += len(ep)
            bar.update(1)
        bar.close()
        ds.finalize()
        write_sources(tmp, entries, root)
        if root.exists():
            old = work_folder(root, REPLACED)
            root.rename(old)
            tmp.rename(root)
            shutil.rmtree(old)
        else:
            tmp.rename(root)
    finally:
        if tmp.exists():
            if ds is not None:
                # Close lerobot's writer first: its finaliser would otherwise write into the
                # folder after it is removed.
                try:
                    ds.finalize()
                except Exception:  # noqa: BLE001, S110 - the folder is discarded anyway
                    pass
            shutil.rmtree(tmp, ignore_errors=True)
