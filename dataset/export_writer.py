"""The part of an export that writes: recordings into a LeRobot dataset, through lerobot's own
writer (``vtb export`` plans and checks first, in :mod:`dataset.export`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import InputFileError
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
from dataset.force_state import state_with_force as with_force_state
from dataset.operator_column import OPERATOR, operator_label
from dataset.sources import SourceEntry
from dataset.video_codecs import Codec
from recorder.content_digest import content_digest
from recorder.reader import read_episode
from recorder.recorded_episode import RecordedEpisode


@dataclass(frozen=True)
class Layout:
    """What every episode of one dataset is written as."""

    size: tuple[int, int]
    """Camera image (height, width), px."""
    state_names: tuple[str, ...]
    state_with_force: bool
    shared: bool
    """The shared-control columns (policy command, intervening) are stored."""
    disturbed: bool
    """The disturbance column is stored."""


def image_size(episode: RecordedEpisode) -> tuple[int, int]:
    if set(episode.images) != set(CAMERAS):
        raise InputFileError(
            episode.path, f"needs both cameras {CAMERAS}, has {sorted(episode.images)}"
        )
    h, w = decode_jpeg(episode.images["left"][0]).shape[:2]
    return h, w


def _frames(episode: RecordedEpisode, state_with_force: bool) -> EpisodeFrames:
    frames = episode_frames(episode)
    if not state_with_force:
        return frames
    v = frames.values
    return EpisodeFrames(
        {**v, STATE: with_force_state(v[STATE], v[WRENCH], v[EFFORT])}, frames.task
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


def create_dataset(root: Path, repo_id: str, codec: Codec, layout: Layout):
    """A new, empty LeRobot dataset at ``root`` (which must not exist)."""
    from lerobot.configs.video import RGBEncoderConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset.create(
        repo_id,
        FPS,
        lerobot_features(
            *layout.size, layout.state_names, shared=layout.shared, disturbed=layout.disturbed
        ),
        root=root,
        robot_type=ROBOT_TYPE,
        use_videos=True,
        rgb_encoder=RGBEncoderConfig(vcodec=codec),
        video_backend="pyav",
    )


def add_episodes(
    ds,
    paths: list[Path],
    layout: Layout,
    skip: Callable[[str], None],
    first_index: int,
    on_added: Callable[[SourceEntry, int], None],
) -> None:
    """Append each recording as one episode (one whose cameras have another size is skipped
    with a line); ``on_added(entry, frames)`` after each, its index counted from
    ``first_index``."""
    index = first_index
    for path in paths:
        ep = read_episode(path)
        if image_size(ep) != layout.size:
            skip(f"{path}: camera size {image_size(ep)} differs from {layout.size}")
            continue
        frames = _shared_columns(_frames(ep, layout.state_with_force), set(ds.meta.features))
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
        success = ep.outcome.success_strict if ep.outcome else None
        digest = content_digest(ep)
        on_added(
            SourceEntry(index, ep.episode_id, str(path), ep.complete, success, digest), len(ep)
        )
        index += 1


def close_quietly(ds) -> None:
    """Close lerobot's writer of a dataset being discarded: its finaliser would otherwise
    write into the folder after it is removed."""
    try:
        ds.finalize()
    except Exception:  # noqa: BLE001, S110 - the folder is discarded anyway
        pass
