"""A backbone's training samples from the export's parquet columns, without decoding videos.

Each sample holds the policy's observation features at the offsets its lerobot configuration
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
    ) -> None:
        rows = ds.hf_dataset.with_format("numpy")
        self.features: dict[str, np.ndarray] = {}
        for key in inputs:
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
        return sample
