"""The paper's "interaction profile along the z-axis", computed from a recorded episode."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from recorder.recorded_episode import RecordedEpisode


@dataclass(frozen=True)
class ZProfile:
    """Per sample (N,): time s, forces N (Franka sign: pressing down is negative), heights m."""

    label: str
    time: np.ndarray
    force_est: np.ndarray
    """Estimated external force along z at the tool point."""
    force_true: np.ndarray
    """Simulator ground truth along z, same sign."""
    z_desired: np.ndarray
    """Tool height from the desired joints."""
    z_executed: np.ndarray
    """Tool height from the measured joints."""

    @property
    def offset(self) -> np.ndarray:
        """Desired minus executed height, m: negative while the compliant arm presses down."""
        return self.z_desired - self.z_executed


def z_profile(episode: RecordedEpisode) -> ZProfile:
    label = episode.episode_id
    if episode.header is not None and episode.header.source != "teleop":
        label += f" ({episode.header.source})"
    return ZProfile(
        label=label,
        time=episode.time,
        force_est=episode.wrench_ext[:, 2],
        force_true=episode.contact_wrench[:, 2],
        z_desired=episode.pose_desired[:, 2],
        z_executed=episode.pose_executed[:, 2],
    )
