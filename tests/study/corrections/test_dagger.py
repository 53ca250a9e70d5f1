"""One toy round of the correction loop, and its resumption."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from adapter.config import AdapterConfig
from adapter.train import TrainConfig, train_adapter
from core.errors import ConfigError
from core.run.run_folder import load_run_config
from core.run.run_status import run_status
from dataset.backbones.hold import HoldBackbone
from dataset.residuals.store import check_residual_set
from recorder.reader import read_episode
from study.corrections.dagger import DaggerConfig, run_dagger
from teleop.config import CameraConfig
from teleop.robot.panda_model import ARM_JOINTS
from tests.bad_input.residual_fixture import synthetic_residuals

SMALL = AdapterConfig(d_model=32, heads=2, layers=1, feedforward=64, step_dim=16, hidden=64)
FEW = TrainConfig(steps=4, chunks_per_batch=4, steps_per_chunk=4, eval_every=2, checkpoint_every=2)


def _demo_adapter(tmp_path: Path) -> Path:
    """An adapter trained (a few steps) on a synthetic demonstration set of hold:50 residuals
    with the export's force names."""
    demos = synthetic_residuals(tmp_path / "demos", episodes=3)
    manifest = json.loads((demos / "manifest.json").read_text())
    manifest["force_names"] = list(ARM_JOINTS)
    (demos / "manifest.json").write_text(json.dumps(manifest))
    run = tmp_path / "demo_adapter"
    train_adapter(demos, run, FEW, SMALL, progress=False)
    return run


def test_a_toy_round_records_exports_builds_and_retrains(tmp_path) -> None:
    adapter = _demo_adapter(tmp_path)
    cfg = DaggerConfig(
        task="pump_bottle",
        adapter=adapter,
        rounds=1,
        episodes=1,
        max_duration=1.0,
        train=FEW,
        camera=CameraConfig(width=32, height=32),
    )
    out = tmp_path / "loop"
    state = run_dagger(cfg, HoldBackbone(50), out, log=lambda line: None)
    round_1 = out / "round_1"
    (rollout,) = sorted((round_1 / "rollouts").glob("*.mcap"))
    ep = read_episode(rollout, images=False)
    assert ep.policy_command is not None and ep.header.policy["adapter"] == str(adapter)
    assert (round_1 / "export/meta/info.json").is_file()
    manifest, _ = check_residual_set(round_1 / "residuals")
    assert manifest["backbone"] == "hold:50" and "intervened_frames" in manifest["counts"]
    run = round_1 / "adapter"
    assert run_status(run).finished
    config = load_run_config(run)
    assert config["init"] == str(adapter)
    assert config["residuals"] == [str(tmp_path / "demos"), str(round_1 / "residuals")]
    assert state["rounds"][0]["episodes"] == 1
    assert state["rounds"][0]["interventions"] == ep.outcome.interventions
    # Resuming does nothing new; other settings are refused.
    mtime = rollout.stat().st_mtime_ns
    again = run_dagger(cfg, HoldBackbone(50), out, log=lambda line: None)
    assert again["rounds"] == state["rounds"] and rollout.stat().st_mtime_ns == mtime
    with pytest.raises(ConfigError, match="episodes"):
        run_dagger(
            DaggerConfig(**{**cfg.__dict__, "episodes": 2}), HoldBackbone(50), out, log=print
        )
    with pytest.raises(ConfigError, match="hold:50"):
        run_dagger(cfg, HoldBackbone(10), tmp_path / "other", log=print)
