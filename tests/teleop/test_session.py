"""An episode: its physics is driven through its inputs only (replaying them reproduces it), and
a trial stops only on a strict verdict that its final judgement keeps."""

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from teleop.robot.follower import Follower
from teleop.session import MONITOR_PERIOD, Episode
from teleop.tasks.base import TaskMonitor, TaskProgress

INPUTS = (
    mujoco.mjtState.mjSTATE_CTRL
    | mujoco.mjtState.mjSTATE_QFRC_APPLIED
    | mujoco.mjtState.mjSTATE_XFRC_APPLIED
)
START = mujoco.mjtState.mjSTATE_INTEGRATION


def _state(model: mujoco.MjModel, data: mujoco.MjData, spec: int) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, out, spec)
    return out


@pytest.mark.parametrize("task", ["insert_plug", "flip_rocker_switch"])
def test_replaying_the_inputs_reproduces_the_episode_exactly(task: str) -> None:
    # The controllers, the operator and the task monitor reach MuJoCo only through actuator
    # and applied forces; benchmarks/teleop_speed.py's bare loop relies on it.
    with Episode(task, 5, render=False) as episode:
        leader = episode.source.leader
        models = [(episode.model, episode.follower.data), (leader.model, leader.data)]
        logs: list[list[np.ndarray]] = [[], []]

        def record(_: Follower) -> None:
            for log, (model, data) in zip(logs, models, strict=True):
                log.append(_state(model, data, INPUTS))

        samples = episode.samples(on_step=record)
        next(samples)
        starts = [_state(model, data, START) for model, data in models]
        first = [data.qpos.copy() for _, data in models]
        for k, _ in enumerate(samples):
            if k == 90:  # 3 s: through the approach into contact
                break
        finals = [data.qpos.copy() for _, data in models]
    assert len(logs[0]) > 2500
    for (model, _), start, log, final, q0 in zip(models, starts, logs, finals, first, strict=True):
        data = mujoco.MjData(model)
        mujoco.mj_setState(model, data, start, START)
        for inputs in log:
            mujoco.mj_setState(model, data, inputs, INPUTS)
            mujoco.mj_step(model, data)
        assert np.array_equal(data.qpos, final)
        assert np.abs(final - q0).max() > 1e-3  # the episode moved both arms


class _OnTheMonitorsBeat(TaskMonitor):
    """The switch's own detent, with a strict verdict that holds only on the monitor's periodic
    updates (every MONITOR_PERIOD physics steps) from 1.01 s: any other look finds it lapsed, as
    the switch's does when the tool comes back onto the rocker between two updates."""

    def __init__(self, inner: TaskMonitor, timestep: float) -> None:
        self.inner, self.timestep = inner, timestep

    def apply(self, data: mujoco.MjData) -> None:
        self.inner.apply(data)

    def update(self, data: mujoco.MjData) -> TaskProgress:
        step = round(data.time / self.timestep)
        progress = self.inner.update(data)
        return replace(progress, strict=data.time > 1.01 and step % MONITOR_PERIOD == 0)


def test_a_trial_stops_only_on_a_verdict_the_end_keeps() -> None:
    with Episode("flip_rocker_switch", 7, render=False) as episode:
        episode.monitor = _OnTheMonitorsBeat(episode.monitor, episode.config.timestep)
        frames = list(episode.samples(stop_when_strict=True))
        result = episode.result
    assert result is not None and result.success_strict
    assert frames[-1].progress.strict
    # 1.034 s is the first sample after 1.01 s, on a verdict of 1.03 s; 1.1 s the first that holds
    assert abs(result.duration - 1.1) < 1e-6
