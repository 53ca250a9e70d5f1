"""What a person's session feeds as it runs: a recorder, a live view, the status line.

Teleop knows nothing of the recorder or the viewer: they implement this interface in their
own packages and the command that wires them lives at a layer that may import them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from teleop.devices.hand_drive import HandDriveSource
    from teleop.devices.replay import TimedInput
    from teleop.sample import Sample
    from teleop.session import Episode


class EpisodeSink(ABC):
    """Called at an episode's start, at each 30 Hz sample, and at its end."""

    @abstractmethod
    def begin(self, episode: Episode, source: HandDriveSource) -> None:
        """A new episode starts (its seed may repeat a discarded one)."""

    @abstractmethod
    def sample(self, sample: Sample, inputs: list[TimedInput]) -> None:
        """One sample and the device polls since the previous one."""

    @abstractmethod
    def end(self, episode: Episode, keep: bool) -> None:
        """The episode is over: kept, or discarded (leave nothing of it)."""

    def interrupt(self, episode: Episode) -> None:
        """Ctrl-C: keep what was recorded as it is. Default: nothing."""
        return None
