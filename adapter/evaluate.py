"""Closed-loop evaluation in simulation: the policy on the follower, recorded to MCAP.

No leader: the same impedance controller and task variation, seeds unseen in training, a 90 s
limit per trial (as in the paper), a trial ends early when the strict criterion holds.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from adapter.checkpoint import load_adapter, load_run_config
from adapter.policy import SlowFastPolicy
from adapter.train_refiner import load_refiner
from dataset.action_space import Space
from dataset.backbone import Backbone
from recorder.record import episode_id, record_episode
from teleop.config import TeleopConfig
from teleop.errors import OutputExistsError
from teleop.session import Episode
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
    on_trial=None,
    refiner_run: str | Path | None = None,
) -> EvalResult:
    """Run ``trials`` trials (seeds seed..seed+trials-1), recording each into ``out``."""
    task_obj = TASKS.create(task)
    adapter = load_adapter(adapter_run) if adapter_run is not None else None
    refiner = load_refiner(refiner_run) if refiner_run is not None else None
    space = Space.JOINT
    if adapter_run is not None:
        space = Space(load_run_config(Path(adapter_run))["manifest"]["space"])
    default = "vt-bridge" if adapter else "refiner" if refiner else "backbone"
    method = method or default
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{episode_id(task, seed + i)}_{method}.mcap" for i in range(trials)]
    for p in paths:
        if p.exists():
            raise OutputExistsError(p)
    config = TeleopConfig(max_duration=max_duration)
    result = EvalResult(task, method)
    for i, path in enumerate(paths):
        trial_seed = seed + i
        holder: dict = {}

        def factory(task_, visible, seed_, holder=holder, trial_seed=trial_seed):
            policy = SlowFastPolicy(
                backbone,
                adapter,
                tool=task_.tool,
                refiner=refiner,
                visible=visible,
                instruction=task_.instruction,
                seed=trial_seed,
                space=space,
                latency_ticks=latency_ticks,
                name=method,
            )
            holder["policy"] = policy
            return policy

        with Episode(task_obj, trial_seed, config, source_factory=factory) as episode:
            holder["policy"].cameras = (
                (lambda ep=episode: ep.cameras.render(ep.follower.data))
                if episode.cameras
                else None
            )
            summary = record_episode(episode, path, source=method, stop_when_strict=True)
        r = summary.result
        outcome = TrialOutcome(
            trial_seed, r.success_strict, r.success_loose, r.duration, str(summary.path)
        )
        result.outcomes.append(outcome)
        result.trials += 1
        result.n_strict += r.success_strict
        result.n_loose += r.success_loose
        if on_trial is not None:
            on_trial(outcome, holder["policy"])
    return result


def write_results(results: list[EvalResult], path: Path) -> None:
    """One JSON entry per (task, method)."""
    if path.exists():
        raise OutputExistsError(path)
    path.write_text(json.dumps([r.to_dict() for r in results], indent=1))
