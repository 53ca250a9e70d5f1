"""A person's episodes, as ``lerobot-record`` runs them: keep, discard and redo, stop."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from teleop.config import TeleopConfig
from teleop.devices.base import EpisodeEvent, InputDevice
from teleop.devices.hand_drive import HandDriveConfig, HandDriveSource
from teleop.devices.pacer import WallClockPacer
from teleop.devices.sink import EpisodeSink
from teleop.robot.leader import Leader
from teleop.sample import EpisodeResult
from teleop.session import Episode
from teleop.tasks.base import Task


@dataclass(frozen=True)
class EpisodeReport:
    result: EpisodeResult
    kept: bool
    event: EpisodeEvent | None
    """What ended it; None when it ran to ``max_duration``."""
    overruns: int
    """Samples that came later than one sample period behind the wall clock (0 unpaced)."""
    pacing_error: float
    """(wall - simulated) / simulated over the episode (0 unpaced)."""


@dataclass
class SessionReport:
    episodes: list[EpisodeReport] = field(default_factory=list)

    @property
    def kept(self) -> list[EpisodeReport]:
        return [e for e in self.episodes if e.kept]


def run_person(
    task: str,
    seed: int,
    device: InputDevice,
    config: TeleopConfig,
    sinks: Sequence[EpisodeSink],
    *,
    render: bool = True,
    pacer: WallClockPacer | None = None,
    max_episodes: int | None = None,
    drive: HandDriveConfig | None = None,
    on_episode: Callable[[EpisodeReport], None] | None = None,
) -> SessionReport:
    """Episodes until the person stops, ``max_episodes`` are kept, or a replay runs out.

    Keep (right arrow, n) moves to the next seed; discard (left arrow, r) records the same seed
    again; stop (Esc, q) keeps the episode and ends. An episode that reaches ``max_duration``
    is kept. ``pacer`` None runs as fast as it can (replays, tests).
    """
    report = SessionReport()
    sources: list[HandDriveSource] = []

    def factory(t: Task, visible: dict[str, float], s: int) -> HandDriveSource:
        leader = Leader(t.tool, config.leader, config.timestep)
        plan = t.plan(visible)
        site = np.array([plan.above[0], plan.above[1], plan.contact_height])
        source = HandDriveSource(leader, device, plan.gripper, drive, site)
        sources.append(source)
        return source

    while not device.exhausted:
        with Episode(task, seed, config, render=render, source_factory=factory) as episode:
            source = sources[-1]
            for sink in sinks:
                sink.begin(episode, source)
            if pacer is not None:
                pacer.start()
            try:
                for sample in episode.samples():
                    inputs = source.drain()
                    for sink in sinks:
                        sink.sample(sample, inputs)
                    if pacer is not None:
                        pacer.wait(sample.time)
            except KeyboardInterrupt:
                for sink in sinks:
                    sink.interrupt(episode)
                raise
            assert episode.result is not None
            event = source.event
            keep = event is not EpisodeEvent.DISCARD
            for sink in sinks:
                sink.end(episode, keep)
            one = EpisodeReport(
                episode.result,
                keep,
                event,
                pacer.overruns if pacer is not None else 0,
                pacer.error if pacer is not None else 0.0,
            )
        report.episodes.append(one)
        if on_episode is not None:
            on_episode(one)
        if event is EpisodeEvent.STOP:
            break
        if keep:
            seed += 1
            if max_episodes is not None and len(report.kept) >= max_episodes:
                break
    return report
