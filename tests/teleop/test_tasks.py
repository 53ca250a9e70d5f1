"""Every registered task: build, step, no NaN, sample schema; detectors on good and bad runs."""

from dataclasses import replace

import numpy as np
import pytest

from teleop.config import CameraConfig, TeleopConfig
from teleop.operator.scripted import ScriptedOperator
from teleop.operator.teleop_source import TeleopSource
from teleop.robot.leader import Leader
from teleop.session import Episode, episode_rngs
from teleop.tasks.base import Task
from teleop.tasks.registry import TASKS

from .helpers import HoldSource

SMALL = TeleopConfig(camera=CameraConfig(width=64, height=48))


@pytest.mark.parametrize("name", TASKS.names())
def test_task_builds_steps_and_matches_the_schema(name: str) -> None:
    with Episode(name, seed=1, config=SMALL, source_factory=lambda *_: HoldSource(0.3)) as ep:
        samples = list(ep.samples())
    assert len(samples) == pytest.approx(0.3 * 30 + 1, abs=1)
    times = np.array([s.time for s in samples])
    assert np.all(np.diff(times) > 0) and np.allclose(np.diff(times), 1 / 30, atol=1.5e-3)
    for s in samples:
        assert s.q.shape == (9,) and s.qd.shape == (9,) and s.tau.shape == (9,)
        assert s.q_des.shape == (7,) and s.tau_ext.shape == (7,)
        assert s.wrench_ext.shape == (6,) and s.contact_wrench.shape == (6,)
        assert s.pose_desired.position.shape == (3,) and s.pose_executed.quaternion.shape == (4,)
        assert np.isclose(np.linalg.norm(s.pose_executed.quaternion), 1.0)
        arrays = [s.q, s.qd, s.tau, s.q_des, s.tau_ext, s.wrench_ext, s.contact_wrench]
        assert all(np.isfinite(a).all() for a in arrays)
        assert s.images is not None and set(s.images) == {"left", "wrist"}
        assert all(img.shape == (48, 64, 3) and img.dtype == np.uint8 for img in s.images.values())
    result = ep.result
    assert result is not None and not result.success_strict and not result.success_loose


@pytest.mark.parametrize("name", TASKS.names())
def test_seed_fixes_the_variation_and_hidden_parameters_vary(name: str) -> None:
    task = TASKS.create(name)
    draws = [task.sample(episode_rngs(seed)[0]) for seed in range(6)]
    assert task.sample(episode_rngs(3)[0]) == draws[3]
    for key in draws[0].hidden:
        values = [d.hidden[key] for d in draws]
        assert np.ptp(values) > 0.0


def _weak_operator(weaken):
    """A source factory whose scripted operator follows a weakened plan (sees hidden params
    only because this test is the judge of the detectors, not a policy)."""

    def factory(task: Task, visible: dict[str, float], seed: int) -> TeleopSource:
        episode_variation = task.sample(episode_rngs(seed)[0])
        plan = weaken(task.plan(visible), episode_variation.hidden)
        leader = Leader(task.tool, SMALL.leader, SMALL.timestep)
        return TeleopSource(leader, ScriptedOperator(plan, episode_rngs(seed)[1]))

    return factory


BAD_RUNS = {
    # The operator is satisfied too early: pressed, but not fully.
    "pump_bottle": (lambda p, h: replace(p, done_cue=0.5, hold=0.0, felt_done=False), True),
    # Stops at 70% of the insertion depth: past the loose criterion (60%), short of the click.
    "insert_plug": (lambda p, h: replace(p, done_cue=0.7, hold=0.0, felt_done=False), True),
    # Touches the rocker without the force to trigger it: contact only.
    "flip_rocker_switch": (lambda p, h: replace(p, force_max=0.5 * h["trigger_force"]), True),
    # Wipes too lightly: no ink comes off.
    "clean_whiteboard": (
        lambda p, h: replace(p, force_start=0.5 * h["ink_force"], passes=1),
        False,
    ),
}


@pytest.mark.parametrize("name", TASKS.names())
def test_detectors_on_good_and_bad_scripted_runs(name: str) -> None:
    with Episode(name, seed=11, config=SMALL, render=False) as ep:
        good = ep.run()
    assert good.success_strict and good.success_loose
    weaken, loose_expected = BAD_RUNS[name]
    with Episode(
        name, seed=11, config=SMALL, render=False, source_factory=_weak_operator(weaken)
    ) as ep:
        bad = ep.run()
    assert not bad.success_strict
    assert bad.success_loose is loose_expected


@pytest.mark.parametrize("name", TASKS.names())
@pytest.mark.parametrize("seed", [21, 22])
def test_scripted_operator_succeeds(name: str, seed: int) -> None:
    with Episode(name, seed=seed, config=SMALL, render=False) as ep:
        result = ep.run()
    assert result.success_strict, result
    assert result.reflex is None
