"""Record scripted teleoperation episodes headless, one MCAP file each, optionally in parallel."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from core.errors import ConfigError, OutputExistsError
from core.executors.base import Executor, report_progress
from core.executors.factory import runs_here
from core.executors.process_pool import ProcessExecutor
from recorder.clock import recording_start_ns
from recorder.metadata import EpisodeHeader, EpisodeOutcome, software_versions
from recorder.scene_frames import SceneFrames, scene_frames
from recorder.writer import EpisodeWriter, LeftoverPartialError, partial_path
from teleop.config import TeleopConfig
from teleop.disturbance.spec import DisturbanceSpec, spec_text
from teleop.sample import EpisodeResult, Sample
from teleop.session import Episode
from teleop.tasks.registry import TASKS


def episode_id(task: str, seed: int) -> str:
    """File stem and identity of a recording."""
    return f"{task}_{seed:06d}"


def episode_seed(seed: int, index: int) -> int:
    """Episode ``index`` of a run started at ``seed`` uses seed + index (any worker count)."""
    return seed + index


@dataclass(frozen=True)
class RecordedSummary:
    """One line of the record command's report."""

    path: Path
    result: EpisodeResult
    megabytes: float
    """Size of the finished file on disk, MB (1e6 bytes)."""


def header_for(
    episode: Episode,
    source: str = "teleop",
    start_time_ns: int | None = None,
    policy: dict[str, str] | None = None,
) -> EpisodeHeader:
    """The start metadata; ``start_time_ns`` defaults to :func:`recording_start_ns`;
    ``policy`` describes a policy that drives (see :class:`EpisodeHeader`)."""
    return EpisodeHeader(
        episode_id=episode_id(episode.task.name, episode.seed),
        task=episode.task.name,
        instruction=episode.task.instruction,
        seed=episode.seed,
        visible=dict(episode.variation.visible),
        hidden=dict(episode.variation.hidden),
        config=asdict(episode.config),
        versions=software_versions(),
        source=source,
        start_time_ns=recording_start_ns() if start_time_ns is None else start_time_ns,
        policy=dict(policy or {}),
        disturbance=spec_text(episode.disturb),
    )


def scene_of(episode: Episode) -> SceneFrames:
    """The robot description, transforms and camera models of an episode's scene."""
    camera = episode.config.camera
    return scene_frames(
        episode.model,
        episode.task.tool,
        dict(episode.variation.visible),
        camera.width,
        camera.height,
    )


class InterventionCount:
    """Counts the operator's interventions and the samples it corrected, from the samples."""

    def __init__(self) -> None:
        self.samples = self.intervening = self.starts = 0
        self.shared = False
        self._was = False

    def add(self, sample: Sample) -> None:
        self.samples += 1
        if sample.shared is None:
            return
        self.shared = True
        now = bool(sample.shared.intervening)
        self.intervening += now
        self.starts += now and not self._was
        self._was = now


def outcome_of(result: EpisodeResult, count: InterventionCount | None = None) -> EpisodeOutcome:
    shared = count is not None and count.shared
    return EpisodeOutcome(
        success_strict=result.success_strict,
        success_loose=result.success_loose,
        duration=result.duration,
        peak_force=result.peak_force,
        finished=result.finished,
        reflex=result.reflex.reason if result.reflex else "",
        interventions=count.starts if shared else None,
        intervened_fraction=count.intervening / max(count.samples, 1) if shared else None,
    )


def record_episode(
    episode: Episode,
    path: Path,
    *,
    source: str = "teleop",
    on_sample: Callable[[float], None] | None = None,
    stop_when_strict: bool = False,
    policy: dict[str, str] | None = None,
) -> RecordedSummary:
    """Run ``episode`` to its end, writing every sample; returns the finished file.
    ``policy`` names the policy that drives (backbone id, adapter run) for the metadata."""
    header = header_for(episode, source, policy=policy)
    count = InterventionCount()
    with EpisodeWriter(path, header, scene=scene_of(episode)) as writer:
        reflexed = False
        for sample in episode.samples(stop_when_strict=stop_when_strict):
            writer.write(sample)
            count.add(sample)
            event = episode.follower.reflex.event
            if event is not None and not reflexed:
                writer.event(event.time, "safety_reflex", event.reason)
                reflexed = True
            if on_sample is not None:
                on_sample(sample.time)
        assert episode.result is not None
        final = writer.finish(outcome_of(episode.result, count))
        return RecordedSummary(final, episode.result, final.stat().st_size / 1e6)


def targets(
    out: Path, task: str, seed: int, episodes: int, skip_finished: bool = False
) -> list[tuple[int, Path]]:
    """(seed, path) per episode; refuses paths that exist already, before any work.

    ``skip_finished`` drops the episodes whose finished file exists instead (resuming a set).
    """
    pairs = [
        (episode_seed(seed, i), out / f"{episode_id(task, episode_seed(seed, i))}.mcap")
        for i in range(episodes)
    ]
    if skip_finished:
        pairs = [(s, path) for s, path in pairs if not path.exists()]
    for _, path in pairs:
        if path.exists():
            raise OutputExistsError(path)
        if partial_path(path).exists():
            raise LeftoverPartialError(partial_path(path))
    return pairs


RecordJob = tuple[str, int, Path, TeleopConfig, tuple[DisturbanceSpec, ...]]
"""(task, seed, output file, configuration, disturbances) of one episode."""


def record_job(job: RecordJob) -> RecordedSummary:
    """One episode in a worker (a pool process or a Ray task)."""
    task, seed, path, config, disturb = job
    # A partial file here is an earlier attempt of this very job (the driver refused existing
    # ones before any job started): a retried task starts the recording again.
    partial_path(path).unlink(missing_ok=True)
    last = [0.0]

    def report(t: float) -> None:
        if t - last[0] >= 1.0:
            report_progress(t - last[0])
            last[0] = t

    with Episode(task, seed, config, disturb=disturb) as episode:
        summary = record_episode(episode, path, on_sample=report)
    report_progress(summary.result.duration - last[0])
    return summary


def _label(job: RecordJob) -> str:
    return f"{job[0]} seed {job[1]} ({job[2]})"


def record_many(
    task: str,
    episodes: int,
    out: Path,
    seed: int,
    workers: int,
    config: TeleopConfig,
    on_episode: Callable[[RecordedSummary], None],
    on_sim_time: Callable[[float], None],
    skip_finished: bool = False,
    executor: Executor | None = None,
    disturb: tuple[DisturbanceSpec, ...] = (),
) -> list[RecordedSummary]:
    """Record ``episodes`` episodes into ``out`` with ``workers`` processes (with
    ``skip_finished``, only those whose file does not exist yet). ``executor`` (default: a
    pool of ``workers`` processes; one worker runs here) says where episodes run. ``disturb``
    records disturbed demonstrations (:mod:`teleop.disturbance`)."""
    TASKS.create(task)
    if episodes < 1:
        raise ConfigError(f"--episodes must be at least 1, got {episodes}")
    if workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (task, s, p, config, disturb) for s, p in targets(out, task, seed, episodes, skip_finished)
    ]
    summaries: list[RecordedSummary] = []
    executor = executor or ProcessExecutor(workers)
    if runs_here(executor):
        for task_name, s, p, cfg, dist in jobs:
            clock = _SimClock(on_sim_time)
            with Episode(task_name, s, cfg, disturb=dist) as episode:
                summary = record_episode(episode, p, on_sample=clock)
            clock.close(summary.result.duration)
            summaries.append(summary)
            on_episode(summary)
        return summaries
    for summary in executor.map_unordered(record_job, jobs, on_progress=on_sim_time, label=_label):
        if not executor.streams_progress:
            on_sim_time(summary.result.duration)
        summaries.append(summary)
        on_episode(summary)
    return sorted(summaries, key=lambda s: s.result.seed)


class _SimClock:
    """Reports simulated time in steps of about a third of a second."""

    def __init__(self, report: Callable[[float], None]) -> None:
        self.report, self.last = report, 0.0

    def __call__(self, t: float) -> None:
        if t - self.last >= 1.0 / 3.0:
            self.report(t - self.last)
            self.last = t

    def close(self, end: float) -> None:
        self.report(end - self.last)
        self.last = end
