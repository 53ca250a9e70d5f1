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

from adapter.checkpoint import load_adapter
from adapter.force_update import ForceUpdate
from adapter.model import ResidualAdapter
from adapter.policy import SlowFastPolicy
from core.errors import (
    ConfigError,
    InputFileError,
    OutputExistsError,
    require_positive,
    require_seed,
)
from core.executors.base import Executor
from core.executors.factory import runs_here
from core.executors.process_pool import ProcessExecutor
from core.run.run_folder import load_run_config
from core.run.run_status import refuse_unfinished
from dataset.backbone import Backbone
from dataset.backbones.registry import make_backbone
from dataset.force_state import reads_force
from dataset.residuals.choices import Space
from dataset.torch_threads import rollout_threads, use_rollout_threads
from recorder.reader import read_episode
from recorder.record import episode_id, record_episode
from recorder.writer import partial_path
from study.evaluation.eval_result import (
    EvalResult,
    TrialOutcome,
    result_of,
    write_results,  # noqa: F401  (its home before eval_result.py)
)
from study.methods.expert_at_contact import ExpertAtContact
from study.methods.privileged_policy import PrivilegedPolicy
from study.methods.refiner_policy import RefinerPolicy
from study.study_config import CHUNK_FORCE_METHOD, TRIAL_LIMIT
from study.training.privileged_adapter import PrivilegedResidualAdapter, load_privileged_adapter
from study.training.refiner import ChunkRefiner
from study.training.train_backbone import refuse_unfinished_backbone
from study.training.train_refiner import load_refiner
from teleop.command_source import CommandSource
from teleop.config import TeleopConfig
from teleop.session import Episode, episode_rngs
from teleop.tasks.base import Task
from teleop.tasks.registry import TASKS


@dataclass(frozen=True)
class _Method:
    """What a trial runs, by name, so that worker processes can load it themselves."""

    task: str
    backbone: str
    """Backbone spec (its id): rebuilt with ``make_backbone`` in a worker."""
    adapter_run: str | None
    refiner_run: str | None
    method: str
    latency_ticks: int
    max_duration: float
    privileged_run: str | None = None
    """A PRIVILEGED residual run: the policy is given the trial's hidden parameters."""
    expert_at_contact: bool = False
    """The scripted operator takes over from the backbone at first contact (a bound)."""
    force_update: ForceUpdate = ForceUpdate.TICK
    """How often the adapter's force window is refreshed (CHUNK: a diagnostic)."""


@dataclass
class _Loaded:
    task: Task
    backbone: Backbone
    adapter: ResidualAdapter | None
    refiner: ChunkRefiner | None
    space: Space
    privileged: PrivilegedResidualAdapter | None = None

    @staticmethod
    def of(m: _Method, backbone: Backbone | None = None) -> _Loaded:
        space = Space.JOINT
        run = m.adapter_run or m.privileged_run
        if run is not None:
            try:
                space = Space(load_run_config(Path(run))["manifest"]["space"])
            except (KeyError, TypeError, ValueError) as exc:
                problem = f"no residual space ({exc})"
                raise InputFileError(Path(run) / "config.json", problem) from None
        return _Loaded(
            TASKS.create(m.task),
            backbone or make_backbone(m.backbone),
            load_adapter(m.adapter_run) if m.adapter_run is not None else None,
            load_refiner(m.refiner_run) if m.refiner_run is not None else None,
            space,
            load_privileged_adapter(m.privileged_run) if m.privileged_run is not None else None,
        )


def _trial(
    m: _Method, loaded: _Loaded, seed: int, path: Path
) -> tuple[TrialOutcome, CommandSource]:
    holder: dict = {}
    config = TeleopConfig(max_duration=m.max_duration)

    def factory(task_, visible, seed_):
        kwargs = dict(
            tool=task_.tool,
            visible=visible,
            instruction=task_.instruction,
            seed=seed,
            space=loaded.space,
            latency_ticks=m.latency_ticks,
            name=m.method,
        )
        if loaded.refiner is not None:
            holder["policy"] = RefinerPolicy(loaded.backbone, loaded.refiner, **kwargs)
        elif loaded.privileged is not None:
            holder["policy"] = PrivilegedPolicy(loaded.backbone, loaded.privileged, **kwargs)
        else:
            holder["policy"] = SlowFastPolicy(
                loaded.backbone, loaded.adapter, force_update=m.force_update, **kwargs
            )
        if m.expert_at_contact:
            operator_rng = episode_rngs(seed_)[1]  # the operator's stream of this seed
            holder["policy"] = ExpertAtContact(
                holder["policy"],
                task_.plan(visible),
                operator_rng,
                tool=task_.tool,
                config=config,
                name=m.method,
            )
        return holder["policy"]

    with Episode(loaded.task, seed, config, source_factory=factory) as episode:
        if loaded.privileged is not None:  # the PRIVILEGED bound alone reads the hidden draw
            holder["policy"].bind_hidden(dict(episode.variation.hidden))
        holder["policy"].cameras = (
            (lambda ep=episode: ep.cameras.render(ep.follower.data)) if episode.cameras else None
        )
        summary = record_episode(episode, path, source=m.method, stop_when_strict=True)
    r = summary.result
    outcome = TrialOutcome(seed, r.success_strict, r.success_loose, r.duration, str(summary.path))
    return outcome, holder["policy"]


def _recorded_outcome(seed: int, path: Path) -> TrialOutcome:
    outcome = read_episode(path, images=False).outcome
    if outcome is None:
        raise InputFileError(path, "an incomplete trial recording (no outcome)")
    return TrialOutcome(
        seed, outcome.success_strict, outcome.success_loose, outcome.duration, str(path)
    )


_worker: tuple[_Method, _Loaded] | None = None


def _init_worker(m: _Method) -> None:
    """Once per worker process (pool or Ray): its torch threads and the method, loaded once."""
    global _worker
    if mp.parent_process() is not None:  # a pool's process: the parent handles Ctrl-C
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    use_rollout_threads()  # one thread whatever the workers: a trial depends on its seed alone
    _worker = m, _Loaded.of(m)


def _work(job: tuple[int, Path]) -> TrialOutcome:
    assert _worker is not None
    # A partial file here is an earlier attempt of this trial (the driver refused or discarded
    # existing ones before any trial started): a retried task records it again.
    partial_path(job[1]).unlink(missing_ok=True)
    return _trial(*_worker, *job)[0]


def evaluate(
    task: str,
    backbone: Backbone,
    adapter_run: str | Path | None,
    trials: int,
    seed: int,
    out: Path,
    *,
    method: str = "",
    latency_ticks: int = 0,
    max_duration: float = TRIAL_LIMIT,
    on_trial: Callable[[TrialOutcome, CommandSource | None], None] | None = None,
    refiner_run: str | Path | None = None,
    privileged_run: str | Path | None = None,
    expert_at_contact: bool = False,
    force_update: ForceUpdate = ForceUpdate.TICK,
    workers: int = 1,
    resume: bool = False,
    allow_unfinished: bool = False,
    on_progress: Callable[[EvalResult], None] | None = None,
    discard_interrupted: bool = False,
    log: Callable[[str], None] = print,
    executor: Executor | None = None,
) -> EvalResult:
    """Run ``trials`` trials (seeds seed..seed+trials-1), recording each into ``out``.

    With ``workers`` > 1 the trials run in that many processes, each loading the backbone by
    its id; ``on_trial`` then gets no policy (None). ``executor`` (default: those processes)
    runs them elsewhere, as Ray tasks. Outcomes are in seed order either way.
    ``resume`` reads the outcome of trials already recorded in ``out`` instead of refusing
    them (an interrupted trial's ``.partial`` file is still refused). ``privileged_run`` (a
    PRIVILEGED residual run) and ``expert_at_contact`` run the two bounds. ``force_update``
    CHUNK holds the adapter's force window at each chunk's start (a diagnostic of the fast
    loop, method ``vt-bridge-chunk-force`` by default). A run or backbone
    trained fewer steps than asked is refused unless ``allow_unfinished``. ``on_progress`` gets
    the result so far (seed order) after every trial, so a caller can keep it. With
    ``resume`` and ``discard_interrupted``, an interrupted trial's ``.partial`` recording is
    removed (and ``log``ged) and the trial run again.
    """
    require_positive("--trials", trials)
    require_seed("--seed", seed)
    require_positive("--workers", workers)
    require_positive("--limit", max_duration)
    if latency_ticks < 0:
        raise ConfigError(f"--latency must be 0 or more, got {latency_ticks}")
    given = {
        "vt-bridge": adapter_run,
        "refiner": refiner_run,
        "privileged-residual": privileged_run,
        "expert-at-contact": expert_at_contact or None,
    }
    chosen = [name for name, value in given.items() if value is not None]
    if len(chosen) > 1:
        raise ConfigError(f"give at most one of {', '.join(given)}; got {', '.join(chosen)}")
    force_update = ForceUpdate(force_update)
    if force_update is not ForceUpdate.TICK and adapter_run is None:
        raise ConfigError(f"--force-update {force_update.value} needs --adapter")
    alone = "force-backbone" if reads_force(backbone.state_names) else "backbone"
    default = chosen[0] if chosen else alone
    if force_update is ForceUpdate.CHUNK:
        default = CHUNK_FORCE_METHOD
    m = _Method(
        task,
        backbone.id,
        None if adapter_run is None else str(adapter_run),
        None if refiner_run is None else str(refiner_run),
        method or default,
        latency_ticks,
        max_duration,
        None if privileged_run is None else str(privileged_run),
        expert_at_contact,
        force_update,
    )
    refuse_unfinished_backbone(backbone.id, allow_unfinished)
    for flag, run in (
        ("--adapter", adapter_run),
        ("--refiner", refiner_run),
        ("--privileged-adapter", privileged_run),
    ):
        if run is not None:
            refuse_unfinished(run, flag, allow_unfinished)
    loaded = _Loaded.of(m, backbone)  # also checks the runs before any trial
    out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (seed + i, out / f"{episode_id(task, seed + i)}_{m.method}.mcap") for i in range(trials)
    ]
    outcomes: list[TrialOutcome] = []
    for job in list(jobs):
        interrupted = partial_path(job[1])
        if resume and discard_interrupted and interrupted.exists() and not job[1].exists():
            log(f"{interrupted}: an interrupted trial, discarded and run again")
            interrupted.unlink()
        if job[1].exists() and resume:
            outcomes.append(_recorded_outcome(*job))
            jobs.remove(job)
        elif job[1].exists() or partial_path(job[1]).exists():
            raise OutputExistsError(job[1] if job[1].exists() else partial_path(job[1]))

    def finished(outcome: TrialOutcome, policy: CommandSource | None) -> None:
        outcomes.append(outcome)
        if on_trial is not None:
            on_trial(outcome, policy)
        if on_progress is not None:
            on_progress(result_of(task, m.method, outcomes))

    executor = executor or ProcessExecutor(workers)
    if runs_here(executor):
        with rollout_threads():
            for job in jobs:
                finished(*_trial(m, loaded, *job))
    elif jobs:
        for outcome in executor.map_unordered(
            _work,
            jobs,
            setup=_init_worker,
            setup_args=(m,),
            label=lambda job: f"{task} seed {job[0]} ({job[1]})",
        ):
            finished(outcome, None)
    return result_of(task, m.method, outcomes)
