"""A command source in which a policy drives and an operator rides along (shadow labels,
shared control, an expert taking over): the policy's camera feed is the source's."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from teleop.command_source import CommandSource

CameraFeed = Callable[[], dict[str, np.ndarray]]
"""Renders the cameras now: name -> (H, W, 3) uint8 image."""


class PolicyDriven(CommandSource):
    """Holds ``policy`` (a CommandSource) and hands it the session's camera feed."""

    policy: CommandSource

    @property
    def cameras(self) -> CameraFeed | None:
        return getattr(self.policy, "cameras", None)

    @cameras.setter
    def cameras(self, source: CameraFeed | None) -> None:
        self.policy.cameras = source  # type: ignore[attr-defined]
