"""Episode-level checks of the robot layer, for validation only."""

from __future__ import annotations

from teleop.config import TeleopConfig
from teleop.robot.estimation_error import EstimationError, ForceComparison
from teleop.robot.follower import Follower
from teleop.session import Episode


def estimation_error(task: str, seed: int, config: TeleopConfig | None = None) -> EstimationError:
    """Run one scripted teleoperation episode (no cameras) and compare estimate and truth
    (:class:`teleop.robot.estimation_error.ForceComparison`)."""
    cfg = config or TeleopConfig()
    with Episode(task, seed, cfg, render=False) as episode:
        comparison = ForceComparison(cfg, episode.model, episode.robot)

        def compare(f: Follower) -> None:
            comparison.step(f, episode.progress.contact)

        for _ in episode.samples(on_step=compare):
            pass
    return comparison.result(task, seed)
