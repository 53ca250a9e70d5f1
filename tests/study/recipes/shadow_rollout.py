"""A shadow rollout to measure labels on: a stand-in policy that presses short of the pump's
force, the scripted operator labelling it in shadow, recorded."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from recorder.record import record_episode
from teleop.config import CameraConfig, TeleopConfig
from teleop.operator.shadow import shadow_operator
from teleop.session import Episode, episode_rngs
from tests.teleop.helpers import ShortPressSource

TASK = "pump_bottle"


def short_press_rollout(path: Path) -> Path:
    """Record seed 3 of the pump for 6 s: the policy holds 4 mm into the pump, on the aim."""
    config = TeleopConfig(max_duration=6.0, camera=CameraConfig(width=32, height=24))

    def make(task, visible, seed):
        plan = task.plan(visible)
        policy = ShortPressSource(
            np.asarray(plan.above), plan.contact_height, np.zeros(3), -0.004, 6.0
        )
        return shadow_operator(policy, task, visible, episode_rngs(seed)[1], config)

    with Episode(TASK, 3, config, source_factory=make) as episode:
        record_episode(episode, path, source="test-policy")
    return path
