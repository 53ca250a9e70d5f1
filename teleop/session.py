"""One episode: a task scene, the follower, a command source, detectors and cameras."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import mujoco
import numpy as np

from teleop.cameras import CameraRig
from teleop.command_source import CommandSource
from teleop.config import ARM_DOF, HOME_Q, TeleopConfig
from teleop.disturbance.injector import Disturbance
from teleop.disturbance.spec import DisturbanceSpec
from teleop.operator.felt_click import Role
from teleop.operator.scripted import ScriptedOperator
from teleop.operator.teleop_source import TeleopSource
from teleop.robot.follower import Follower
from teleop.robot.geoms import RobotGeoms
from teleop.robot.ground_truth import contact_wrench
from teleop.robot.leader import Leader
from teleop.sample import EpisodeResult, Pose, Sample
from teleop.scene import scene_spec
from teleop.tasks.base import Task, TaskProgress, TaskVariation
from teleop.tasks.registry import TASKS

MONITOR_PERIOD = 10
"""Physics steps between detector updates (100 Hz)."""


def _quat_xyzw(rotation: np.ndarray) -> np.ndarray:
    wxyz = np.zeros(4)
    mujoco.mju_mat2Quat(wxyz, rotation.flatten())
    return np.array([wxyz[1], wxyz[2], wxyz[3], wxyz[0]])


def episode_rngs(seed: int) -> tuple[np.random.Generator, np.random.Generator, int]:
    """The episode's independent streams: task variation, operator, sensor-noise seed."""
    variation, operator, noise = np.random.SeedSequence(seed).spawn(3)
    return (
        np.random.default_rng(variation),
        np.random.default_rng(operator),
        int(noise.generate_state(1)[0]),
    )


def disturbance_rng(seed: int) -> np.random.Generator:
    """The episode's fourth stream, for injected disturbances: the first three are those of
    :func:`episode_rngs` whatever is drawn here (a spawned child depends on its index only)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(3,)))


class Episode:
    """Build with a task and seed; iterate :meth:`samples`; read :attr:`result` at the end.

    ``source`` defaults to bilateral teleoperation with the task's scripted operator. A
    ``source_factory`` receives the task, its visible variation and the seed and returns any
    other :class:`CommandSource` (a policy). ``disturb`` injects seeded disturbances between
    the source's command and the follower (:mod:`teleop.disturbance`): the follower tracks the
    command plus the disturbance, and the samples keep the source's command as ``q_des``.
    """

    def __init__(
        self,
        task: str | Task,
        seed: int,
        config: TeleopConfig | None = None,
        *,
        render: bool = True,
        source_factory: Callable[[Task, dict[str, float], int], CommandSource] | None = None,
        disturb: tuple[DisturbanceSpec, ...] = (),
    ) -> None:
        self.config = config if config is not None else TeleopConfig()
        self.task = TASKS.create(task) if isinstance(task, str) else task
        self.seed = seed
        variation_rng, operator_rng, noise_seed = episode_rngs(seed)
        self.variation: TaskVariation = self.task.sample(variation_rng)
        camera = self.config.camera
        spec = scene_spec(self.task.tool, offscreen=(camera.width, camera.height))
        spec.option.timestep = self.config.timestep
        self.task.build(spec, self.variation)
        self.model = spec.compile()
        self.follower = Follower(self.model, self.task.tool, self.config, noise_seed)
        self.monitor = self.task.monitor(self.model, self.variation)
        self.robot = RobotGeoms.of(self.model)
        if source_factory is None:
            leader = Leader(self.task.tool, self.config.leader, self.config.timestep)
            plan = self.task.plan(dict(self.variation.visible))
            # Disturbed, its hand's motion is not the part's: it judges a click as when correcting.
            role = Role.CORRECTION if disturb else Role.TELEOPERATION
            operator = ScriptedOperator(plan, operator_rng, role=role)
            self.source: CommandSource = TeleopSource(leader, operator)
        else:
            self.source = source_factory(self.task, dict(self.variation.visible), seed)
        self.disturb = tuple(disturb)
        self.disturbance = (
            Disturbance(self.disturb, self.follower.dynamics, disturbance_rng(seed))
            if self.disturb
            else None
        )
        self._label = self.follower.q_des
        """The source's command (7,) rad: what the follower tracks, less any disturbance."""
        self.cameras = CameraRig(self.model, self.config.camera) if render else None
        self.progress = TaskProgress()
        self.result: EpisodeResult | None = None
        self._peak_force = 0.0

    def __enter__(self) -> Episode:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Release the renderer; safe to call twice."""
        if self.cameras is not None:
            self.cameras.close()
            self.cameras = None

    def _sample(self) -> Sample:
        f = self.follower
        q_full = f.data.qpos[:9].copy()
        q_des = f.q_des if self.disturbance is None else self._label
        pos_d, rot_d = f.tool_pose(q_des)
        pos_e, rot_e = f.tool_pose(f.q[:ARM_DOF])
        truth_point = f.dynamics.tool_pose(q_full)[0]
        self._peak_force = max(self._peak_force, float(np.linalg.norm(f.wrench_ext[:3])))
        return Sample(
            time=f.time,
            q=f.q.copy(),
            qd=f.qd.copy(),
            tau=f.measured_torque(),
            q_des=q_des.copy(),
            gripper_command=f.gripper_command,
            pose_desired=Pose(pos_d, _quat_xyzw(rot_d)),
            pose_executed=Pose(pos_e, _quat_xyzw(rot_e)),
            wrench_ext=f.wrench_ext.copy(),
            tau_ext=f.tau_ext.copy(),
            contact_wrench=contact_wrench(self.model, f.data, self.robot, truth_point),
            leader=self.source.leader_state(),
            progress=self.progress,
            phase=self.source.phase,
            images=self.cameras.render(f.data) if self.cameras is not None else None,
            shared=self.source.shared_state(),
            disturbance=self.disturbance.state() if self.disturbance is not None else None,
            label=self.source.label(),
        )

    def samples(
        self,
        *,
        stop_when_strict: bool = False,
        on_step: Callable[[Follower], None] | None = None,
    ) -> Iterator[Sample]:
        """Run the episode at the physics rate, yielding a sample at the sample rate.

        It ends when the command source finishes, at ``max_duration``, or, with
        ``stop_when_strict``, when the strict criterion holds on the current state
        (evaluation trials), so the final verdict agrees with the stop.
        ``on_step`` is called after every physics step (validation at 1 kHz).
        """
        cfg = self.config
        f = self.follower
        f.reset(np.asarray(HOME_Q), self.task.plan(dict(self.variation.visible)).gripper)
        self.source.reset(f)
        self._label = f.q_des
        mujoco.mj_forward(self.model, f.data)
        self.progress = self.monitor.update(f.data)
        steps_per_sample = 1.0 / (cfg.sample_rate * cfg.timestep)
        max_steps = int(round(cfg.max_duration / cfg.timestep))
        next_sample, k = 0.0, 0
        yield self._sample()
        for step in range(1, max_steps + 1):
            command = self.source.step(f, self.progress.phase_cue)
            if self.disturbance is None:
                f.command(command.q_des, command.gripper)
            else:
                self._label = command.q_des
                offset = self.disturbance.step(f.time, self.source.phase, command.q_des, f.q)
                f.command(command.q_des + offset, command.gripper)
            self.monitor.apply(f.data)
            f.step()
            if on_step is not None:
                on_step(f)
            if step % MONITOR_PERIOD == 0:
                self.progress = self.monitor.update(f.data)
            if step >= next_sample + steps_per_sample - 1e-6:
                k += 1
                next_sample = k * steps_per_sample
                f.check_finite()
                yield self._sample()
                if self.source.finished:
                    break
                if stop_when_strict and self.progress.strict:
                    # The verdict may be MONITOR_PERIOD - 1 steps old and the switch's can lapse
                    # (its tool back on the rocker): stop only on one the final verdict keeps.
                    self.progress = self.monitor.update(f.data)
                    if self.progress.strict:
                        break
        self.progress = self.monitor.finish(f.data)
        self.result = EpisodeResult(
            task=self.task.name,
            instruction=self.task.instruction,
            seed=self.seed,
            variation=self.variation,
            success_strict=self.progress.strict,
            success_loose=self.progress.loose or self.progress.strict,
            duration=f.time,
            peak_force=self._peak_force,
            reflex=f.reflex.event,
            finished=self.source.finished,
        )

    def run(self) -> EpisodeResult:
        """Run to the end, discarding the samples."""
        for _ in self.samples():
            pass
        assert self.result is not None
        return self.result
