"""Training: the loss falls, runs resume and repeat, the step input matters (an ablation)."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from adapter.checkpoint import load_adapter
from adapter.config import AdapterConfig
from adapter.train import TrainConfig, split_episodes, train_adapter
from core.errors import OutputExistsError
from core.run.run_folder import latest_checkpoint
from dataset.backbones.hold import HoldBackbone
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualEpisode
from vtb.cli import main

SMALL = AdapterConfig(d_model=32, heads=2, layers=1, feedforward=64, step_dim=16, hidden=64)
FAST = TrainConfig(
    steps=60,
    chunks_per_batch=8,
    steps_per_chunk=4,
    eval_every=30,
    checkpoint_every=30,
    val_fraction=0.5,
    lr=1e-3,
)


@pytest.fixture(scope="module")
def residuals(exported, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("res") / "hold"
    build_residuals(
        exported,
        HoldBackbone(),
        out,
        ResidualConfig(stride=2),
        progress=False,
        log=lambda line: None,
    )
    return out


def test_training_reduces_the_loss_and_checkpoints(residuals, tmp_path) -> None:
    run = tmp_path / "run"
    first = train_adapter(
        residuals, run, TrainConfig(**{**FAST.__dict__, "steps": 1}), SMALL, progress=False
    )
    lines: list[str] = []
    final = train_adapter(residuals, run, FAST, resume=True, progress=False, log=lines.append)
    assert final["step"] == 60
    steps = [line for line in lines if ": step " in line]  # the bar's stand-in, per checkpoint
    assert [line.split(": step ")[1].split(",")[0] for line in steps] == ["30 of 60", "60 of 60"]
    assert all(", val " in line for line in steps)
    # The loss on fixed batches of the training episodes falls; the validation loss is reported
    # on the held-out episode too (it is noisy with two short episodes, so not asserted).
    assert final["fit_loss"] < 0.6 * first["fit_loss"]
    assert np.isfinite(final["val_loss"])
    config = json.loads((run / "config.json").read_text())
    assert config["split"]["train"] and config["split"]["validation"]
    assert not set(config["split"]["train"]) & set(config["split"]["validation"])
    assert latest_checkpoint(run).name == "step_0000060"
    assert (latest_checkpoint(run) / "model.safetensors").is_file()
    model = load_adapter(run)
    assert torch.allclose(
        model.scale,
        torch.tensor(
            json.loads((residuals / "stats.json").read_text())["target_abs_p99_contact"]
        ).clamp_min(1e-4),
    )
    with pytest.raises(OutputExistsError):
        train_adapter(residuals, run, FAST, SMALL, progress=False)


def _same_weights(a: Path, b: Path) -> bool:
    sa, sb = load_adapter(a).state_dict(), load_adapter(b).state_dict()
    return sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)


def test_training_is_deterministic(residuals, tmp_path) -> None:
    a = train_adapter(residuals, tmp_path / "a", FAST, SMALL, progress=False)
    b = train_adapter(residuals, tmp_path / "b", FAST, SMALL, progress=False)
    assert a == b
    assert _same_weights(tmp_path / "a", tmp_path / "b")


class _Killed(BaseException):
    """The process gone without a signal handler running (SIGKILL, a power cut)."""


def test_a_run_killed_and_resumed_ends_bitwise_as_one_never_stopped(residuals, tmp_path) -> None:
    straight = train_adapter(residuals, tmp_path / "a", FAST, SMALL, progress=False)

    def die(line: str) -> None:  # right after the checkpoint of step 30 is in place
        if "step 30 of 60" in line:
            raise _Killed

    with pytest.raises(_Killed):
        train_adapter(residuals, tmp_path / "b", FAST, SMALL, progress=False, log=die)
    quiet = dict(progress=False, log=lambda line: None)
    resumed = train_adapter(residuals, tmp_path / "b", FAST, SMALL, resume=True, **quiet)
    assert resumed == straight
    assert _same_weights(tmp_path / "a", tmp_path / "b")


def test_train_adapter_command(residuals, tmp_path, capsys) -> None:
    out = tmp_path / "cli"
    assert (
        main(
            [
                "train-adapter",
                str(residuals),
                "--out",
                str(out),
                "--steps",
                "2",
                "--batch-size",
                "16",
                "--device",
                "cpu",
                "--quiet",
            ]
        )
        == 0
    )
    assert "train_loss" in capsys.readouterr().out
    assert main(["train-adapter", str(residuals), "--out", str(out), "--steps", "2"]) == 2
    assert main(["train-adapter", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
    assert "not a residual dataset" in capsys.readouterr().err


def _synthetic_step_dataset(root: Path, episodes: int = 6) -> Path:
    """Targets that depend only on the step k: the chunk and forces are the same at every k."""
    rng = np.random.default_rng(0)
    (root / "episodes").mkdir(parents=True)
    h, n = 50, 80
    for e in range(episodes):
        chunks = np.repeat(rng.normal(0, 0.1, (n, 1, 8)), h, axis=1)
        targets = np.tile(0.02 * np.sin(2 * np.pi * np.arange(h) / h)[None, :, None], (n, 1, 8))
        ResidualEpisode(
            chunks, np.arange(n), targets, rng.normal(0, 1, (n + h, 7)), np.ones(n + h, dtype=bool)
        ).save(root / "episodes" / f"{e:06d}.npz")
    stats = {
        "chunk": {"mean": [0.0] * 8, "std": [0.1] * 8},
        "forces": {"mean": [0.0] * 7, "std": [1.0] * 7},
        "target_abs_p99_contact": [0.025] * 8,
    }
    manifest = {
        "counts": {"episodes": episodes},
        "action_names": ["a"] * 8,
        "force_names": ["f"] * 7,
        "config": {"horizon": h, "window": 50},
    }
    (root / "stats.json").write_text(json.dumps(stats))
    (root / "manifest.json").write_text(json.dumps(manifest))
    return root


def test_ablation_the_decoder_needs_the_step_index(tmp_path) -> None:
    data = _synthetic_step_dataset(tmp_path / "steps")
    cfg = TrainConfig(
        steps=150,
        chunks_per_batch=8,
        steps_per_chunk=8,
        eval_every=150,
        checkpoint_every=150,
        lr=2e-3,
        val_fraction=0.34,
    )
    with_step = train_adapter(data, tmp_path / "with", cfg, SMALL, progress=False)
    without = AdapterConfig(**{**SMALL.__dict__, "step_dim": 0})
    no_step = train_adapter(data, tmp_path / "without", cfg, without, progress=False)
    print(f"step ablation, val loss: {with_step['val_loss']:.3f} / {no_step['val_loss']:.3f}")
    assert with_step["val_loss"] < 0.3 * no_step["val_loss"], (with_step, no_step)


def test_split_holds_out_whole_episodes() -> None:
    train, val = split_episodes(10, 0.2, seed=3)
    assert len(val) == 2 and sorted(train + val) == list(range(10))
