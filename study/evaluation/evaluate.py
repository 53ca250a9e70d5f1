"""Closed-loop evaluation in simulation: the policy on the follower, recorded to MCAP.

No leader: the same impedance controller and task variation, seeds unseen in training, a 90 s
limit per trial (as in the paper), a trial ends early when the strict criterion holds.
Besides the backbone alone, VT-Bridge and the refiner, two bounds run here: the PRIVILEGED
residual (given the trial's hidden parameters, the only policy that is) and the scripted
operator taking over at first contact (a leader inside the bound, not recorded).
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from core.errors import ConfigError, InputFileError, OutputExistsError
from core.executors.base import Executor
from core.executors.factory import runs_here
from core.executors.process_pool import ProcessExecutor
from core.run.interrupt_guard import InterruptGuard
from core.run.run_folder import load_run_config
from core.run.run_status import refuse_unfinished
from dataset.backbone import Backbone
from dataset.backbones.registry import make_backbone
from dataset.residuals.choices import Space
from dataset.torch_threads import rollout_threads, use_rollout_threads
from recorder.reader import read_episode
from recorder.record import episode_id, record_episode
from recorder.writer import partial_path
from study.evaluation.eval_result import EvalResult, TrialOutcome, result_of
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.entry import Method, TrialContext
from study.methods.names import MethodName
from study.methods.registry import METHODS
from study.training.train_backbone import refuse_unfinished_backbone
from teleop.command_source import CommandSource
from teleop.config import TeleopConfig
from teleop.session import Episode
from teleop.tasks.base import Task
from teleop.tasks.registry import TASKS


@dataclass(frozen=True)
class _Job:
    """What a trial runs, by name, so that worker processes can load it themselves."""

    task: str
    backbone: str
    """Backbone spec (its id): rebuilt with ``make_backbone`` in a worker."""
    method: MethodName
    run: str | None
    name: str
    latency_ticks: int
    max_duration: float
    prefetch_ticks: int = 0

    @property
    def entry(self) -> Method:
        return METHODS[self.method]


@dataclass
class _Loaded:
    task: Task
    backbone: Backbone
    model: Any
    space: Space

    @staticmethod
    def of(job: _Job, backbone: Backbone | None = None) -> _Loaded:
        entry = job.entry
        space = Space.JOINT
        if entry.space_from_run and job.run is not None:
            try:
                space = Space(load_run_config(Path(job.run))["manifest"]["space"])
            except (KeyError, TypeError, ValueError) as exc:
                problem = f"no residual space ({exc})"
                raise InputFileError(Path(job.run) / "config.json", problem) from None
        return _Loaded(
            TASKS.create(job.task),
            backbone or make_backbone(job.backbone),
            entry.load(job.run) if entry.load is not None and job.run is not None else None,
            space,
        )


def _trial(job: _Job, loaded: _Loaded, seed: int, path: Path) -> tuple[TrialOutcome, CommandSource]:
    holder: dict = {}
    config = TeleopConfig(max_duration=job.max_duration)

    def factory(task_: Task, visible: dict[str, float], seed_: int) -> CommandSource:
        ctx = TrialContext(
            loaded.backbone,
            loaded.model,
            task_,
            visible,
            seed_,
            loaded.space,
            job.latency_ticks,
            job.name,
            config,
            prefetch_ticks=job.prefetch_ticks,
        )
        holder["policy"] = job.entry.build(ctx)
        return holder["policy"]

    with Episode(loaded.task, seed, config, source_factory=factory) as episode:
        if job.entry.reads_hidden:  # the PRIVILEGED bound alone reads the hidden draw
            holder["policy"].bind_hidden(dict(episode.variation.hidden))
        holder["policy"].cameras = (
            (lambda ep=episode: ep.cameras.render(ep.follower.data)) if episode.cameras else None
        )
        summary = record_episode(episode, path, source=job.name, stop_when_strict=True)
    r = summary.result
    policy = holder["policy"]
    outcome = TrialOutcome(
        seed, r.success_strict, r.success_loose, r.duration, str(summary.path), *_timing(policy)
    )
    return outcome, policy


def _timing(policy: CommandSource) -> tuple[float | None, float | None]:
    """(backbone s, added s) per chunk of a slow-fast policy's trial; None without chunks."""
    calls = getattr(policy, "backbone_calls", 0)
    if not calls:
        return None, None
    return policy.backbone_seconds / calls, policy.added_seconds / calls


def _recorded_outcome(seed: int, path: Path) -> TrialOutcome:
    outcome = read_episode(path, images=False).outcome
    if outcome is None:
        raise InputFileError(path, "an incomplete trial recording (no outcome)")
    return TrialOutcome(
        seed, outcome.success_strict, outcome.success_loose, outcome.duration, str(path)
    )


_worker: tuple[_Job, _Loaded] | None = None


def _init_worker(job: _Job) -> None:
    """Once per worker process (pool or Ray): its torch threads and the method, loaded once."""
    global _worker
    if mp.parent_process() is not None:  # a pool's process: the parent handles Ctrl-C
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    use_rollout_threads()  # one thread whatever the workers: a trial depends on its seed alone
    _worker = job, _Loaded.of(job)


def _work(trial: tuple[int, Path]) -> TrialOutcome:
    assert _worker is not None
    # A partial file here is an earlier attempt of this trial (the driver refused or discarded
    # existing ones before any trial started): a retried task records it again.
    partial_path(trial[1]).unlink(missing_ok=True)
    return _trial(*_worker, *trial)[0]


def _job_of(method: MethodRun, s: EvalSettings) -> _Job:
    """The method's job, its runs checked (given when needed, trained as far as asked)."""
    entry = METHODS[method.method]
    if entry.needs_run and method.run is None:
        raise ConfigError(f"{entry.name} needs {entry.run_flag}")
    if not entry.needs_run and method.run is not None:
        raise ConfigError(f"{entry.name} takes no run, got {method.run}")
    refuse_unfinished_backbone(method.backbone.id, s.allow_unfinished)
    if method.run is not None and entry.run_flag is not None:
        refuse_unfinished(method.run, entry.run_flag, s.allow_unfinished)
    run = None if method.run is None else str(method.run)
    return _Job(
        s.task,
        method.backbone.id,
        entry.name,
        run,
        method.table_name,
        s.latency_ticks,
        s.max_duration,
        s.prefetch_ticks,
    )


def evaluate(
    method: MethodRun,
    settings: EvalSettings,
    *,
    on_trial: Callable[[TrialOutcome, CommandSource | None], None] | None = None,
    on_progress: Callable[[EvalResult], None] | None = None,
    log: Callable[[str], None] = print,
    executor: Executor | None = None,
    on_start: Callable[[], None] | None = None,
) -> EvalResult:
    """Run ``settings.trials`` trials of ``method``, each recorded into ``settings.out``.

    With ``workers`` > 1 the trials run in that many processes, each loading the backbone by
    its id; ``on_trial`` then gets no policy (None). ``executor`` (default: those processes)
    runs them elsewhere, as Ray tasks. Outcomes are in seed order either way. An interrupted
    trial's ``.partial`` file is refused, or with ``resume`` and ``discard_interrupted``
    removed (and ``log``ged) and the trial run again. ``on_progress`` gets the result so far
    (seed order) after every trial, so a caller can keep it. Trials run here stop on SIGINT or
    SIGTERM once the trial under way is recorded and passed on, raising ``Interrupted``.
    ``on_start`` runs once the method and its runs are checked and ``out`` exists, before any
    trial (a caller keeps its settings there then, not beside a refused method).
    """
    s = settings
    s.check()
    job = _job_of(method, s)
    loaded = _Loaded.of(job, method.backbone)  # also checks the run before any trial
    if s.prefetch_ticks >= loaded.backbone.horizon:
        raise ConfigError(
            f"--prefetch must be less than the chunk's {loaded.backbone.horizon} ticks, got "
            f"{s.prefetch_ticks}"
        )
    s.out.mkdir(parents=True, exist_ok=True)
    if on_start is not None:
        on_start()
    trials = [
        (s.seed + i, s.out / f"{episode_id(s.task, s.seed + i)}_{job.name}.mcap")
        for i in range(s.trials)
    ]
    outcomes: list[TrialOutcome] = []
    for trial in list(trials):
        interrupted = partial_path(trial[1])
        if s.resume and s.discard_interrupted and interrupted.exists() and not trial[1].exists():
            log(f"{interrupted}: an interrupted trial, discarded and run again")
            interrupted.unlink()
        if trial[1].exists() and s.resume:
            outcomes.append(_recorded_outcome(*trial))
            trials.remove(trial)
        elif trial[1].exists() or partial_path(trial[1]).exists():
            raise OutputExistsError(trial[1] if trial[1].exists() else partial_path(trial[1]))

    def finished(outcome: TrialOutcome, policy: CommandSource | None) -> None:
        outcomes.append(outcome)
        if on_trial is not None:
            on_trial(outcome, policy)
        if on_progress is not None:
            on_progress(result_of(s.task, job.name, outcomes))

    executor = executor or ProcessExecutor(s.workers)
    if runs_here(executor):
        # A signal stops the trials once the one under way is kept: a KeyboardInterrupt raised
        # inside a binding's argument conversion (MuJoCo's, pybind11) would surface as a
        # TypeError instead. Worker processes get the signal themselves.
        with rollout_threads(), InterruptGuard() as guard:
            for i, trial in enumerate(trials):
                finished(*_trial(job, loaded, *trial))
                if i + 1 < len(trials):
                    guard.raise_if_interrupted(f"{len(outcomes)} of {s.trials} trials kept")
    elif trials:
        for outcome in executor.map_unordered(
            _work,
            trials,
            setup=_init_worker,
            setup_args=(job,),
            label=lambda trial: f"{s.task} seed {trial[0]} ({trial[1]})",
        ):
            finished(outcome, None)
    return result_of(s.task, job.name, outcomes)
