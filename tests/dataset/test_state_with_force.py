"""``vtb export --state-with-force``: force inside observation.state, and lerobot-train on it."""

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from core.errors import ConfigError
from dataset.export import export
from dataset.features import EFFORT, STATE, WRENCH
from dataset.force_state import FORCE_STATE_NAMES
from recorder.reader import read_episode
from vtb.cli import main

ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def force_root(recordings, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("force") / "root"
    export(
        [recordings / "pump_bottle_000001.mcap", recordings / "pump_bottle_000002.mcap"],
        root,
        include_incomplete=True,
        state_with_force=True,
        log=lambda line: None,
        progress=False,
    )
    return root


def test_state_holds_joints_wrench_and_torques_with_names(force_root, recordings) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    features = json.loads((force_root / "meta/info.json").read_text())["features"]
    assert tuple(features[STATE]["names"]) == FORCE_STATE_NAMES and features[STATE]["shape"] == [21]
    assert features[WRENCH]["shape"] == [6] and features[EFFORT]["shape"] == [7]  # they stay
    ds = LeRobotDataset("local/vtb", root=force_root, video_backend="pyav")
    mcap = read_episode(recordings / "pump_bottle_000001.mcap", images=False)
    rows = ds.hf_dataset.select(range(len(mcap))).with_format("numpy")
    state = np.stack(rows[STATE])
    assert np.allclose(state[:, :7], mcap.q[:, :7], atol=1e-6)
    assert np.allclose(state[:, 7], mcap.q[:, 7:9].mean(axis=1), atol=1e-7)
    assert np.allclose(state[:, 8:14], mcap.wrench_ext, atol=1e-4)
    assert np.allclose(state[:, 14:], mcap.tau_ext, atol=1e-4)
    assert np.array_equal(state[:, 8:14], np.stack(rows[WRENCH]))
    assert np.abs(mcap.wrench_ext[:, 2]).max() > 3.0  # the pump is pressed: force is there
    stats = json.loads((force_root / "meta/stats.json").read_text())[STATE]
    assert len(stats["mean"]) == 21


def test_append_refuses_another_state_layout(force_root, recordings, tmp_path) -> None:
    root = tmp_path / "copy"
    shutil.copytree(force_root, root)
    with pytest.raises(ConfigError, match="with force.*--state-with-force"):
        export([recordings], root, include_incomplete=True, log=lambda line: None, progress=False)


def test_lerobot_train_runs_act_on_it_and_the_checkpoint_is_a_backbone(force_root, tmp_path):
    out = tmp_path / "act"
    args = [
        str(ROOT / ".venv/bin/lerobot-train"),
        "--dataset.repo_id=local/vtb",
        f"--dataset.root={force_root}",
        "--dataset.video_backend=pyav",
        "--policy.type=act",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--policy.pretrained_backbone_weights=null",
        "--policy.chunk_size=10",
        "--policy.n_action_steps=10",
        "--policy.dim_model=32",
        "--policy.n_heads=2",
        "--policy.dim_feedforward=64",
        "--policy.n_encoder_layers=1",
        "--policy.n_decoder_layers=1",
        "--steps=3",
        "--batch_size=2",
        "--num_workers=0",
        "--save_freq=3",
        "--log_freq=1",
        f"--output_dir={out}",
        "--wandb.enable=false",
    ]
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-3000:]
    losses = [float(x) for x in re.findall(r"step:\d+ .*? loss:([0-9.]+)", done.stderr)]
    assert len(losses) == 3 and np.isfinite(losses).all()
    model = out / "checkpoints/last/pretrained_model"
    config = json.loads((model / "config.json").read_text())
    assert config["input_features"][STATE]["shape"] == [21]
    res = tmp_path / "res"
    argv = ["residuals", str(force_root), "--backbone", f"lerobot:{model}", "--out", str(res)]
    assert main([*argv, "--stride", "40", "--horizon", "10", "--window", "10", "--quiet"]) == 0
    assert json.loads((res / "manifest.json").read_text())["counts"]["samples"] > 0
