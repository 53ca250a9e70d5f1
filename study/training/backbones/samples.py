"""A backbone's training samples from the export's parquet columns, without decoding videos.

Each sample holds the policy's observation features (camera frames, when given, from frames
decoded once: ``study.training.backbones.frames``) at the offsets its lerobot configuration
asks for (``observation_delta_indices``; none: the current frame alone, no time axis) and the
action chunk at ``action_delta_indices``, with ``action_is_pad`` where an offset leaves the
episode (the frame is then the episode's first or last, as lerobot's own loader pads).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from dataset.features import ACTION, EFFORT, STATE, WRENCH
from dataset.force_state import PLAIN_STATE_NAMES, state_with_force


class ChunkSamples(torch.utils.data.Dataset):
    """(observation features, action chunk, padding flags) per frame of a LeRobot dataset."""

    def __init__(
        self,
        ds,
        inputs: Sequence[str],
        action_offsets: Sequence[int],
        observation_offsets: Sequence[int] | None = None,
        with_force: bool = False,
        frames: dict[str, np.ndarray] | None = None,
        tasks: Sequence[str] | None = None,
    ) -> None:
        rows = ds.hf_dataset.with_format("numpy")
        self.frames = frames or {}
        """Camera key -> (N, 3, h, w) uint8, the current frame of each row."""
        self.tasks = tasks
        """Each row's instruction, for a language-conditioned policy."""
        self.features: dict[str, np.ndarray] = {}
        for key in inputs:
            if key not in self.frames:
                self.features[key] = np.asarray(rows[key], dtype=np.float32)
        state = self.features.get(STATE)
        if with_force and state is not None and state.shape[1] == len(PLAIN_STATE_NAMES):
            self.features[STATE] = state_with_force(
                state,
                np.asarray(rows[WRENCH], dtype=np.float32),
                np.asarray(rows[EFFORT], dtype=np.float32),
            )
        self.action = np.asarray(rows[ACTION], dtype=np.float32)
        episode = np.asarray(rows["episode_index"])
        self.action_offsets = np.asarray(action_offsets)
        self.observation_offsets = (
            None if observation_offsets is None else np.asarray(observation_offsets)
        )
        first: dict[int, int] = {}
        last: dict[int, int] = {}
        for i, e in enumerate(episode.tolist()):
            first.setdefault(e, i)
            last[e] = i
        self.start = np.array([first[e] for e in episode.tolist()])
        self.end = np.array([last[e] for e in episode.tolist()])

    def __len__(self) -> int:
        return len(self.action)

    def __getitem__(self, i: int) -> dict:
        idx = i + self.action_offsets
        pad = (idx > self.end[i]) | (idx < self.start[i])
        sample = {ACTION: self.action[np.clip(idx, self.start[i], self.end[i])]}
        sample["action_is_pad"] = pad
        if self.observation_offsets is None:
            for key, column in self.features.items():
                sample[key] = column[i]
        else:
            obs = np.clip(i + self.observation_offsets, self.start[i], self.end[i])
            for key, column in self.features.items():
                sample[key] = column[obs]
        for key, frames in self.frames.items():
            sample[key] = torch.from_numpy(frames[i]).float() / 255.0
        if self.tasks is not None:
            sample["task"] = self.tasks[i]
        return sample
