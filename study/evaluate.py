"""Closed-loop evaluation in simulation: the policy on the follower, recorded to MCAP.

No leader: the same impedance controller and task variation, seeds unseen in training, a 90 s
limit per trial (as in the paper), a trial ends early when the strict criterion holds.
"""

from __future__ import annotations

import json
import multiprocessing as mp
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch

from adapter.checkpoint import load_adapter, load_run_config
from adapter.model import ResidualAdapter
from adapter.policy import SlowFastPolicy
from dataset.action_space import Space
from dataset.backbone import Backbone
from dataset.backbones.registry import make_backbone
from recorder.reader import read_episode
from recorder.record import episode_id, record_episode
from recorder.writer import partial_path
from study.refiner import ChunkRefiner
from study.refiner_policy import RefinerPolicy
from study.train_refiner import load_refiner
from teleop.config import TeleopConfig
from teleop.errors import ConfigError, InputFileError, OutputExistsError
from teleop.session import Episode
from teleop.tasks.base import Task
from teleop.tasks.registry import TASKS

TRIAL_LIMIT = 90.0
"""s, the paper's time limit per trial."""


@dataclass(frozen=True)
class TrialOutcome:
    seed: int
    strict: bool
    loose: bool
    duration: float
    file: str


@dataclass
class EvalResult:
    task: str
    method: str
    trials: int = 0
    n_strict: int = 0
    n_loose: int = 0
    outcomes: list[TrialOutcome] = field(default_factory=list)

    @property
    def sr_strict(self) -> float:
        return self.n_strict / self.trials if self.trials else 0.0

    @property
    def sr_loose(self) -> float:
        return self.n_loose / self.trials if self.trials else 0.0

    @property
    def rho_sl(self) -> float | None:
        """N_strict / N_loose, None when nothing reached the loose criterion."""
        return self.n_strict / self.n_loose if self.n_loose else None

    def to_dict(self) -> dict:
        return {
            "task": self.task,
            "method": self.method,
            "trials": self.trials,
            "n_strict": self.n_strict,
            "n_loose": self.n_loose,
            "sr_strict": self.sr_strict,
            "sr_loose": self.sr_loose,
            "rho_sl": self.rho_sl,
            "outcomes": [asdict(o) for o in self.outcomes],
        }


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


@dataclass
class _Loaded:
    task: Task
    backbone: Backbone
    adapter: ResidualAdapter | None
    refiner: ChunkRefiner | None
    space: Space

    @staticmethod
    def of(m: _Method, backbone: Backbone | None = None) -> _Loaded:
        space = Space.JOINT
        if m.adapter_run is not None:
            space = Space(load_run_config(Path(m.adapter_run))["manifest"]["space"])
        return _Loaded(
            TASKS.create(m.task),
            backbone or make_backbone(m.backbone),
            load_adapter(m.adapter_run) if m.adapter_run is not None else None,
            load_refiner(m.refiner_run) if m.refiner_run is not None else None,
            space,
        )


def _trial(
    m: _Method, loaded: _Loaded, seed: int, path: Path
) -> tuple[TrialOutcome, SlowFastPolicy]:
    holder: dict = {}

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
        else:
            holder["policy"] = SlowFastPolicy(loaded.backbone, loaded.adapter, **kwargs)
        return holder["policy"]

    config = TeleopConfig(max_duration=m.max_duration)
    with Episode(loaded.task, seed, config, source_factory=factory) as episode:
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
    global _worker
    torch.set_num_threads(1)  # one process per core
    _worker = m, _Loaded.of(m)


def _work(job: tuple[int, Path]) -> TrialOutcome:
    assert _worker is not None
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
    on_trial: Callable[[TrialOutcome, SlowFastPolicy | None], None] | None = None,
    refiner_run: str | Path | None = None,
    workers: int = 1,
    resume: bool = False,
) -> EvalResult:
    """Run ``trials`` trials (seeds seed..seed+trials-1), recording each into ``out``.

    With ``workers`` > 1 the trials run in that many processes, each loading the backbone by
    its id; ``on_trial`` then gets no policy (None). Outcomes are in seed order either way.
    ``resume`` reads the outcome of trials already recorded in ``out`` instead of refusing
    them (an interrupted trial's ``.partial`` file is still refused).
    """
    if workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    if adapter_run is not None and refiner_run is not None:
        raise ConfigError("give either an adapter (VT-Bridge) or a refiner, not both")
    default = "vt-bridge" if adapter_run else "refiner" if refiner_run else "backbone"
    m = _Method(
        task,
        backbone.id,
        None if adapter_run is None else str(adapter_run),
        None if refiner_run is None else str(refiner_run),
        method or default,
        latency_ticks,
        max_duration,
    )
    loaded = _Loaded.of(m, backbone)  # also checks the runs before any trial
    out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (seed + i, out / f"{episode_id(task, seed + i)}_{m.method}.mcap") for i in range(trials)
    ]
    outcomes: list[TrialOutcome] = []
    for job in list(jobs):
        if job[1].exists() and resume:
            outcomes.append(_recorded_outcome(*job))
            jobs.remove(job)
        elif job[1].exists() or partial_path(job[1]).exists():
            raise OutputExistsError(job[1] if job[1].exists() else partial_path(job[1]))
    if workers == 1:
        for job in jobs:
            outcome, policy = _trial(m, loaded, *job)
            outcomes.append(outcome)
            if on_trial is not None:
                on_trial(outcome, policy)
    elif jobs:
        ctx = mp.get_context("spawn")  # each worker makes its own GL context
        with ctx.Pool(min(workers, len(jobs)), initializer=_init_worker, initargs=(m,)) as pool:
            for outcome in pool.imap_unordered(_work, jobs):
                outcomes.append(outcome)
                if on_trial is not None:
                    on_trial(outcome, None)
    result = EvalResult(task, m.method)
    for outcome in sorted(outcomes, key=lambda o: o.seed):
        result.outcomes.append(outcome)
        result.trials += 1
        result.n_strict += outcome.strict
        result.n_loose += outcome.loose
    return result


def write_results(results: list[EvalResult], path: Path) -> None:
    """One JSON entry per (task, method)."""
    if path.exists():
        raise OutputExistsError(path)
    path.write_text(json.dumps([r.to_dict() for r in results], indent=1))
