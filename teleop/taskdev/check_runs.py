"""The episodes the conformance check runs: headless (no cameras), through :class:`Episode`.

An operator run keeps what the properties need: the outcome, the progress at every sample, a
digest of the sample stream, and (when asked) the leader's 1 kHz commands for a replay.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from teleop.command_source import CommandSource, FollowerReadout, JointCommand
from teleop.config import TeleopConfig
from teleop.operator.plan import OperatorPlan
from teleop.sample import EpisodeResult, Sample
from teleop.scene import scene_spec
from teleop.session import Episode, episode_rngs
from teleop.tasks.base import Task, TaskMonitor, TaskProgress, TaskVariation

TaskFactory = Callable[[], Task]
"""A fresh task per call (``TASKS.create`` of a name, or a Task class)."""


@dataclass(frozen=True)
class OperatorRun:
    """One episode of the task's scripted operator."""

    seed: int
    result: EpisodeResult
    progress: tuple[TaskProgress, ...]
    """At every sample, then the final verdict."""
    digests: tuple[str, ...]
    """Per sample, a digest of every numeric channel, the progress and the phase."""
    commands: tuple[JointCommand, ...]
    """The leader's commands at 1 kHz; empty unless asked for."""


class SameVisible(Task):
    """A task whose visible placement is pinned; the hidden parameters still vary with the
    seed (the replay runs on these episodes, the operator beside it)."""

    def __init__(self, inner: Task, visible: dict[str, float]) -> None:
        self.inner, self.visible = inner, dict(visible)
        self.name, self.instruction, self.tool = inner.name, inner.instruction, inner.tool  # type: ignore[misc]

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        return TaskVariation(dict(self.visible), self.inner.sample(rng).hidden)

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        self.inner.build(spec, variation)

    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        return self.inner.monitor(model, variation)

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        return self.inner.plan(visible)


class Replay(CommandSource):
    """Plays back recorded 1 kHz joint commands open loop, then holds the last one for 0.5 s."""

    def __init__(self, commands: tuple[JointCommand, ...]) -> None:
        self.commands, self.index = commands, 0

    def reset(self, follower: FollowerReadout) -> None:
        self.index = 0

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        command = self.commands[min(self.index, len(self.commands) - 1)]
        self.index += 1
        return command

    @property
    def finished(self) -> bool:
        return self.index >= len(self.commands) + 500


def _digest_sample(s: Sample) -> str:
    h = hashlib.blake2b(digest_size=16)
    for array in (
        s.q,
        s.qd,
        s.tau,
        s.q_des,
        s.pose_desired.position,
        s.pose_executed.position,
        s.wrench_ext,
        s.tau_ext,
        s.contact_wrench,
    ):
        h.update(np.ascontiguousarray(array, dtype=float).tobytes())
    p = s.progress
    h.update(repr((s.time, s.gripper_command, p.phase_cue, p.contact, p.loose, p.strict)).encode())
    h.update(s.phase.encode())
    return h.hexdigest()


def operator_run(
    task: Task, seed: int, config: TeleopConfig, *, keep_commands: bool = False
) -> OperatorRun:
    """Run the task's scripted operator on ``seed`` without cameras."""
    commands: list[JointCommand] = []
    progress: list[TaskProgress] = []
    digests: list[str] = []
    with Episode(task, seed, config, render=False) as episode:
        if keep_commands:
            step = episode.source.step

            def keeping(follower: FollowerReadout, cue: float) -> JointCommand:
                command = step(follower, cue)
                commands.append(JointCommand(np.array(command.q_des), command.gripper))
                return command

            episode.source.step = keeping  # type: ignore[method-assign]
        for sample in episode.samples():
            progress.append(sample.progress)
            digests.append(_digest_sample(sample))
        progress.append(episode.progress)
        assert episode.result is not None
        return OperatorRun(seed, episode.result, tuple(progress), tuple(digests), tuple(commands))


def replay_run(
    task: Task, seed: int, config: TeleopConfig, commands: tuple[JointCommand, ...]
) -> EpisodeResult:
    """The recorded commands replayed open loop on ``seed``: the episode's result."""
    with Episode(
        task, seed, config, render=False, source_factory=lambda *_: Replay(commands)
    ) as ep:
        return ep.run()


def plan_seen(task: Task, seed: int, hidden_seed: int | None) -> tuple[OperatorPlan, TaskVariation]:
    """The plan the task makes on ``seed``'s visible placement, after ``sample``, ``build`` and
    ``monitor`` ran as in an episode; with ``hidden_seed``, the task first also draws that
    seed's variation and the scene gets its hidden values (the visible ones stay ``seed``'s)."""
    variation = task.sample(episode_rngs(seed)[0])
    if hidden_seed is not None:
        other = task.sample(episode_rngs(hidden_seed)[0])
        variation = TaskVariation(dict(variation.visible), dict(other.hidden))
    spec = scene_spec(task.tool, offscreen=(64, 64))
    task.build(spec, variation)
    model = spec.compile()
    task.monitor(model, variation)
    return task.plan(dict(variation.visible)), variation
