"""An episode's physics is driven through its inputs only: replaying them reproduces it."""

import mujoco
import numpy as np
import pytest

from teleop.robot.follower import Follower
from teleop.session import Episode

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
