"""Offscreen rendering of the scene's ``left`` and ``wrist`` cameras."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.config import CameraConfig
from teleop.scene import CAMERAS


class CameraRig:
    """One MuJoCo renderer for both cameras; ``close()`` is safe to call twice."""

    def __init__(self, model: mujoco.MjModel, config: CameraConfig) -> None:
        self._renderer: mujoco.Renderer | None = mujoco.Renderer(model, config.height, config.width)
        self.names = CAMERAS

    def render(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """RGB images (H, W, 3) uint8 keyed by camera name."""
        if self._renderer is None:
            raise RuntimeError("camera rig is closed")
        images = {}
        for name in self.names:
            self._renderer.update_scene(data, name)
            images[name] = self._renderer.render().copy()
        return images

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
