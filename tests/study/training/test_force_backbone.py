"""The force backbone: the wrench and external torques are in its state, in training and in eval."""

import json
from dataclasses import dataclass, field

import numpy as np
import pytest

from adapter.policy import SlowFastPolicy
from dataset.backbones.hold import HoldBackbone
from dataset.backbones.registry import make_backbone
from dataset.features import ENV_STATE, STATE, joint_state
from dataset.force_state import FORCE_STATE_NAMES, PLAIN_STATE_NAMES
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualDataset
from recorder.reader import read_episode
from study.evaluation.evaluate import evaluate
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.names import MethodName
from study.training.train_backbone import BackboneTrainConfig, train_backbone
from teleop.tasks.registry import TASKS

SMALL_ACT = dict(steps=3, dim_model=32, heads=2, feedforward=64)


@pytest.fixture(scope="module")
def force_backbone(exported, tmp_path_factory):
    out = tmp_path_factory.mktemp("fb") / "ckpt"
    summary = train_backbone(
        exported, out, BackboneTrainConfig(**SMALL_ACT, with_force=True), progress=False
    )
    return out, summary


@dataclass
class Readout:
    """A stand-in for the follower's measured signals (teleop.command_source.FollowerReadout)."""

    q: np.ndarray = field(default_factory=lambda: np.r_[np.linspace(-0.5, 0.5, 7), 0.02, 0.02])
    qd: np.ndarray = field(default_factory=lambda: np.zeros(9))
    wrench_ext: np.ndarray = field(default_factory=lambda: np.array([1.0, -2, -30, 0.1, 0.2, 0.3]))
    tau_ext: np.ndarray = field(default_factory=lambda: np.arange(1.0, 8.0))
    time: float = 0.0


def _policy(backbone) -> SlowFastPolicy:
    task = TASKS.create("pump_bottle")
    visible = {"bottle_x": 0.5, "bottle_y": 0.0}
    return SlowFastPolicy(
        backbone, None, tool=task.tool, visible=visible, instruction=task.instruction, seed=0
    )


def test_the_force_backbone_is_trained_on_force(force_backbone) -> None:
    out, summary = force_backbone
    assert summary["with_force"] and summary["state_names"] == list(FORCE_STATE_NAMES)
    config = json.loads((out / "config.json").read_text())
    assert config["input_features"][STATE]["shape"] == [len(FORCE_STATE_NAMES)]
    assert "wrench_fz" in FORCE_STATE_NAMES and "tau_ext_panda_joint7" in FORCE_STATE_NAMES
    backbone = make_backbone(f"lerobot:{out}")
    assert backbone.state_names == FORCE_STATE_NAMES
    state = np.zeros(len(FORCE_STATE_NAMES))
    env = np.array([0.5, 0.0])
    free = backbone.predict_chunk({STATE: state, ENV_STATE: env})
    state[FORCE_STATE_NAMES.index("wrench_fz")] = -30.0
    pressed = backbone.predict_chunk({STATE: state, ENV_STATE: env})
    assert free.shape == (50, 8) and not np.allclose(free, pressed)  # the force reaches it


def test_the_eval_observation_carries_the_measured_force(force_backbone) -> None:
    backbone = make_backbone(f"lerobot:{force_backbone[0]}")
    readout = Readout()
    state = _policy(backbone)._observation(readout)[STATE]
    assert state.shape == (21,)
    np.testing.assert_array_equal(state[:8], joint_state(readout.q))
    np.testing.assert_array_equal(state[8:14], readout.wrench_ext)
    np.testing.assert_array_equal(state[14:], readout.tau_ext)
    # A force-free backbone is unaffected: the joints alone.
    assert HoldBackbone().state_names == PLAIN_STATE_NAMES
    plain = _policy(HoldBackbone())._observation(readout)[STATE]
    np.testing.assert_array_equal(plain, joint_state(readout.q))


def test_a_force_free_backbone_stays_force_free(exported, tmp_path) -> None:
    summary = train_backbone(
        exported, tmp_path / "plain", BackboneTrainConfig(**SMALL_ACT), progress=False
    )
    assert not summary["with_force"] and summary["state_names"] == list(PLAIN_STATE_NAMES)
    assert make_backbone(f"lerobot:{tmp_path / 'plain'}").state_names == PLAIN_STATE_NAMES


def test_the_force_backbone_runs_in_eval_and_in_residuals(force_backbone, exported, tmp_path):
    backbone = make_backbone(f"lerobot:{force_backbone[0]}")
    result = evaluate(
        MethodRun(MethodName.FORCE_BACKBONE, backbone),
        EvalSettings("pump_bottle", trials=1, seed=940, out=tmp_path / "trials", max_duration=0.5),
    )
    ep = read_episode(result.outcomes[0].file, images=False)
    assert ep.complete and ep.header.source == "force-backbone" and np.isfinite(ep.q_des).all()
    res = tmp_path / "res"
    build_residuals(
        exported, backbone, res, ResidualConfig(stride=20), progress=False, log=lambda x: None
    )
    assert ResidualDataset(res).episodes[0].chunks.shape[1:] == (50, 8)
