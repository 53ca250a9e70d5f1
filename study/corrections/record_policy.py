"""Record policy rollouts under shared control: the policy drives, the operator may correct.

``vtb record-policy`` lives in the study, not in the recorder: building a policy from a SPEC
needs the adapter and the backbones, and the recorder (a lower layer) must not import them.
The recorder's own pieces do the writing (``record_episode``, ``targets``); teleop's
:mod:`teleop.operator.shared_control` does the sharing. Each file holds ``/policy/command``,
``/operator/correction``, ``intervening`` in ``/task/progress`` and, in its ``episode``
metadata, the policy (backbone id, adapter run) and the operator's effort.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from adapter.checkpoint import load_adapter
from adapter.model import ResidualAdapter
from adapter.policy import SlowFastPolicy
from core.errors import ConfigError, InputFileError, require_positive, require_seed
from core.partial import partial_path
from core.run.atomic_file import write_json_atomic
from core.run.run_folder import load_run_config
from core.run.run_status import refuse_unfinished
from core.run.settings_check import read_settings, refuse_changed
from dataset.backbone import Backbone
from dataset.residuals.choices import Space
from dataset.torch_threads import rollout_threads
from recorder.metadata import LABELLER
from recorder.reader import read_episode
from recorder.record import RecordedSummary, episode_id, episode_seed, record_episode, targets
from study.training.train_backbone import refuse_unfinished_backbone
from teleop.command_source import CommandSource
from teleop.config import CameraConfig, TeleopConfig
from teleop.operator.shadow import shadow_operator
from teleop.operator.shared_control import shared_control
from teleop.session import Episode, episode_rngs
from teleop.tasks.base import Task
from teleop.tasks.registry import TASKS

METHOD = "shared-control"
"""The ``source`` of a shared-control recording."""

SETTINGS_FILE = "record_policy.json"
"""In the output folder: the settings its episodes were recorded with (``--resume`` keeps
them)."""


@dataclass(frozen=True)
class PolicyRecording:
    """What a shared-control recording run needs, checked before any episode runs."""

    task: str
    backbone: Backbone
    adapter_run: Path | None
    """A finished train-adapter run, or None for the backbone alone."""
    correct: bool
    """The operator may intervene; False records plain rollouts (it only rides along)."""
    max_duration: float = 40.0
    """s per episode; an episode also ends at strict success or when the operator is done."""
    camera: CameraConfig = CameraConfig()
    shadow: bool = False
    """The operator labels the rollout in shadow (:mod:`teleop.operator.shadow`) instead of
    riding along: it never takes over, and its desired command is recorded at every frame."""

    def __post_init__(self) -> None:
        if self.shadow and self.correct:
            raise ConfigError("an operator labelling in shadow never corrects: drop --correct")

    def policy_info(self) -> dict[str, str]:
        info = {
            "backbone": self.backbone.id,
            "adapter": "" if self.adapter_run is None else str(self.adapter_run),
            "correct": "true" if self.correct else "false",
        }
        if self.shadow:
            info[LABELLER] = "operator"
        return info

    def settings(self, seed: int) -> dict:
        """What a ``--resume`` must share with the recording it continues, keyed by flag."""
        adapter = None if self.adapter_run is None else str(self.adapter_run.resolve())
        return {
            "--task": self.task,
            "--policy": self.backbone.id,
            "--adapter": adapter,
            "--correct": self.correct,
            "--seed": seed,
            "--limit": self.max_duration,
            "--camera-size": f"{self.camera.width}x{self.camera.height}",
            "--labeller": "operator" if self.shadow else None,
        }


def adapter_space(run: Path) -> Space:
    """The action space a residual run was trained in (its manifest)."""
    try:
        return Space(load_run_config(run)["manifest"]["space"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(run / "config.json", f"no residual space ({exc})") from None


def record_policy(
    job: PolicyRecording,
    episodes: int,
    seed: int,
    out: Path,
    *,
    skip_finished: bool = False,
    allow_unfinished: bool = False,
    on_episode: Callable[[RecordedSummary], None] | None = None,
    log: Callable[[str], None] = print,
) -> list[RecordedSummary]:
    """Record ``episodes`` episodes (seeds seed, seed+1, ...) into ``out``; with
    ``skip_finished`` those already recorded are kept and an interrupted one is recorded again
    (resuming: refused under other settings than ``OUT/record_policy.json`` keeps). Bad input
    is refused first."""
    task = TASKS.create(job.task)
    require_positive("--episodes", episodes)
    require_seed("--seed", seed)
    require_positive("--limit", job.max_duration)
    refuse_unfinished_backbone(job.backbone.id, allow_unfinished)
    adapter: ResidualAdapter | None = None
    space = Space.JOINT
    if job.adapter_run is not None:
        refuse_unfinished(job.adapter_run, "--adapter", allow_unfinished)
        adapter = load_adapter(job.adapter_run)
        space = adapter_space(job.adapter_run)
    settings_file = out / SETTINGS_FILE
    if skip_finished and settings_file.is_file():  # before anything in ``out`` changes
        refuse_changed(out, read_settings(settings_file) or {}, job.settings(seed))
    else:
        targets(out, task.name, seed, episodes, skip_finished)  # refuses leftovers first
    out.mkdir(parents=True, exist_ok=True)
    if skip_finished:  # the same settings: an interrupted episode is this run's own
        for i in range(episodes):
            stale = partial_path(out / f"{episode_id(task.name, episode_seed(seed, i))}.mcap")
            if stale.exists():
                log(f"{stale}: an interrupted episode, recorded again")
                stale.unlink()
    planned = targets(out, task.name, seed, episodes, skip_finished)
    write_json_atomic(settings_file, {"settings": job.settings(seed)})
    config = TeleopConfig(max_duration=job.max_duration, camera=job.camera)
    summaries = []
    with rollout_threads():
        for s, path in planned:
            summaries.append(_record_one(job, task, adapter, space, config, s, path))
            if on_episode is not None:
                on_episode(summaries[-1])
    return summaries


def _record_one(
    job: PolicyRecording,
    task: Task,
    adapter: ResidualAdapter | None,
    space: Space,
    config: TeleopConfig,
    seed: int,
    path: Path,
) -> RecordedSummary:
    """One shared-control episode of ``seed``, recorded to ``path``."""

    def factory(task_: Task, visible: dict[str, float], seed_: int) -> CommandSource:
        policy = SlowFastPolicy(
            job.backbone,
            adapter,
            tool=task_.tool,
            visible=visible,
            instruction=task_.instruction,
            seed=seed_,
            space=space,
            name=METHOD,
        )
        operator_rng = episode_rngs(seed_)[1]  # the operator of this seed's demonstration
        if job.shadow:
            return shadow_operator(policy, task_, visible, operator_rng, config)
        return shared_control(
            policy, task_, visible, seed_, operator_rng, config, correct=job.correct
        )

    with Episode(task, seed, config, source_factory=factory) as episode:
        episode.source.cameras = (  # type: ignore[attr-defined]
            (lambda ep=episode: ep.cameras.render(ep.follower.data)) if episode.cameras else None
        )
        return record_episode(
            episode, path, source=METHOD, stop_when_strict=True, policy=job.policy_info()
        )


def operator_effort(paths: list[Path]) -> tuple[int, float]:
    """(interventions, mean fraction of time intervened) over shared-control recordings."""
    count, fractions = 0, []
    for path in paths:
        outcome = read_episode(path, images=False).outcome
        if outcome is None or outcome.interventions is None:
            raise InputFileError(path, "not a finished shared-control recording")
        count += outcome.interventions
        fractions.append(outcome.intervened_fraction or 0.0)
    return count, sum(fractions) / max(len(fractions), 1)
