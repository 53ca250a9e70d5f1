"""The backbone protocol: an observation goes in, an action chunk (H, dim) comes out.

An observation is one LeRobot frame: feature key -> numpy array (images as (3, H, W) float in
[0, 1], as LeRobot returns them), plus ``"task"``, the instruction.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from dataset.force_state import PLAIN_STATE_NAMES

Observation = dict[str, np.ndarray | str]


class Backbone(ABC):
    """A frozen policy that predicts action chunks."""

    horizon: int
    """H, the number of actions in a chunk."""

    @property
    @abstractmethod
    def id(self) -> str:
        """Identifies the backbone and its weights in manifests."""

    @property
    @abstractmethod
    def input_keys(self) -> frozenset[str]:
        """The observation features it reads (never hidden parameters; forces and torques only
        inside ``observation.state``, when :attr:`state_names` says so)."""

    @property
    def state_names(self) -> tuple[str, ...]:
        """The layout of the ``observation.state`` it reads (``dataset.force_state``): the
        joints alone unless a backbone says otherwise."""
        return PLAIN_STATE_NAMES

    @abstractmethod
    def predict_chunk(self, observation: Observation) -> np.ndarray:
        """The next H actions, (H, action_dim), in the dataset's action space."""

    def predict_chunks(self, observations: list[Observation]) -> np.ndarray:
        """The chunks of many observations, (N, H, action_dim); one at a time unless a
        backbone batches them."""
        return np.stack([np.asarray(self.predict_chunk(o), dtype=float) for o in observations])
