"""The PRIVILEGED residual bound: its inputs reach the model, in training and in evaluation."""

import json
import shutil
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import torch

from adapter.checkpoint import load_adapter
from adapter.config import AdapterConfig
from adapter.train import TrainConfig, train_adapter
from core.errors import ConfigError, InputFileError
from dataset.backbones.hold import HoldBackbone
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualEpisode
from dataset.sources import read_sources
from recorder.reader import read_episode
from study.evaluation.evaluate import evaluate
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.names import MethodName
from study.methods.privileged_policy import PrivilegedPolicy
from study.training.hidden_params import HIDDEN_FILE, HiddenTable, build_hidden_table, hidden_table
from study.training.privileged_adapter import PrivilegedResidualAdapter, load_privileged_adapter
from study.training.train_privileged import train_privileged_adapter
from teleop.tasks.registry import TASKS
from tests.adapter.test_train import SMALL
from vtb.cli import main

TINY = TrainConfig(steps=3, chunks_per_batch=4, steps_per_chunk=4, eval_every=3, checkpoint_every=3)


@pytest.fixture(scope="module")
def hold_residuals(exported, tmp_path_factory) -> Path:
    res = tmp_path_factory.mktemp("res") / "hold"
    build_residuals(
        exported, HoldBackbone(), res, ResidualConfig(stride=3), progress=False, log=lambda x: None
    )
    return res


def test_hidden_table_comes_from_the_source_recordings(hold_residuals, exported, tmp_path) -> None:
    table = hidden_table(hold_residuals)
    assert (hold_residuals / HIDDEN_FILE).is_file()
    assert json.loads((hold_residuals / HIDDEN_FILE).read_text())["privileged"] is True
    sources = read_sources(exported)
    assert sorted(table.episodes) == [s.episode_index for s in sources]
    for source in sources:
        hidden = read_episode(source.file, images=False).header.hidden
        assert table.names == tuple(hidden)
        np.testing.assert_allclose(table.episodes[source.episode_index], list(hidden.values()))
    again = HiddenTable.load(hold_residuals / HIDDEN_FILE)
    assert again.names == table.names and again.task == "pump_bottle"
    assert all(np.array_equal(again.episodes[i], v) for i, v in table.episodes.items())
    with pytest.raises(ConfigError, match="missing"):
        table.vector({table.names[0]: 1.0})
    # A residual set whose recordings are gone is refused: they hold the hidden parameters.
    root, res = tmp_path / "root", tmp_path / "res"
    shutil.copytree(exported, root)
    res.mkdir()
    moved = [dict(asdict(s), file=str(tmp_path / f"gone_{s.episode_index}.mcap")) for s in sources]
    (root / "meta/vtb_sources.json").write_text(json.dumps(moved))
    (res / "manifest.json").write_text(
        json.dumps({"source": {"root": str(root)}, "counts": {"episodes": len(sources)}})
    )
    with pytest.raises(InputFileError, match="gone_0.mcap"):
        build_hidden_table(res)


def test_the_hidden_vector_reaches_the_model_with_checked_shapes() -> None:
    cfg = AdapterConfig(**{**SMALL.__dict__})
    names = ("full_force", "preload", "height_offset")
    torch.manual_seed(0)
    model = PrivilegedResidualAdapter(cfg, names)
    model.set_hidden_statistics(np.array([[30.0, 20.0, 0.0], [50.0, 40.0, 0.004]]))
    b = 3
    z_a = model.encode_chunk(torch.randn(b, cfg.horizon, cfg.action_dim))
    forces, step = torch.randn(b, cfg.window, cfg.force_dim), torch.tensor([0, 5, 9])
    action = torch.randn(b, cfg.action_dim)
    low, high = torch.tensor([[30.0, 20.0, 0.0]] * b), torch.tensor([[50.0, 40.0, 0.004]] * b)
    out = model.residual(z_a, forces, step, action, low)
    assert out.shape == (b, cfg.action_dim)
    assert torch.equal(out, torch.zeros_like(out))  # zero output layer: the identity at start
    with pytest.raises(ConfigError, match="hidden parameters"):
        model.residual(z_a, forces, step, action)
    with pytest.raises(ConfigError, match="shape"):
        model.residual(z_a, forces, step, action, low[:, :2])
    torch.nn.init.normal_(model.decoder[-1].weight, std=0.1)  # as trained weights would be
    a, c = (
        model.residual(z_a, forces, step, action, low),
        model.residual(z_a, forces, step, action, high),
    )
    assert not torch.allclose(a, c)


def _episode_dataset(root: Path, hidden: list[float]) -> Path:
    """Same chunks and forces in every episode; targets set by the episode's hidden value."""
    rng = np.random.default_rng(0)
    (root / "episodes").mkdir(parents=True)
    h, n = 50, 40
    chunks = np.repeat(rng.normal(0, 0.1, (1, 1, 8)), h, axis=1).repeat(n, axis=0)
    forces = rng.normal(0, 1, (n + h, 7))
    for e, value in enumerate(hidden):
        targets = np.full((n, h, 8), 0.002 * (value - 40.0))
        contact = np.ones(n + h, dtype=bool)
        ResidualEpisode(chunks, np.arange(n), targets, forces, contact).save(
            root / "episodes" / f"{e:06d}.npz"
        )
    stats = {
        "chunk": {"mean": [0.0] * 8, "std": [0.1] * 8},
        "forces": {"mean": [0.0] * 7, "std": [1.0] * 7},
        "target_abs_p99_contact": [0.025] * 8,
    }
    manifest = {
        "counts": {"episodes": len(hidden)},
        "action_names": ["a"] * 8,
        "force_names": ["f"] * 7,
        "config": {"horizon": h, "window": 50},
    }
    (root / "stats.json").write_text(json.dumps(stats))
    (root / "manifest.json").write_text(json.dumps(manifest))
    HiddenTable(
        "pump_bottle", ("full_force",), {e: np.array([v]) for e, v in enumerate(hidden)}
    ).save(root / HIDDEN_FILE)
    return root


def test_training_feeds_each_episode_its_hidden_parameters(tmp_path) -> None:
    data = _episode_dataset(tmp_path / "set", [30.0, 36.0, 44.0, 50.0])
    cfg = TrainConfig(
        steps=120,
        chunks_per_batch=8,
        steps_per_chunk=4,
        eval_every=120,
        checkpoint_every=120,
        lr=2e-3,
        val_fraction=0.0,
    )
    privileged = train_privileged_adapter(data, tmp_path / "priv", cfg, SMALL, progress=False)
    plain = train_adapter(data, tmp_path / "plain", cfg, SMALL, progress=False)
    # Chunks and forces are the same in every episode: only the hidden input explains targets.
    assert privileged["fit_loss"] < 0.3 * plain["fit_loss"], (privileged, plain)
    config = json.loads((tmp_path / "priv" / "config.json").read_text())
    assert config["method"] == "privileged-residual"
    assert "PRIVILEGED" in config["privileged"]["label"]
    assert config["privileged"]["hidden_names"] == ["full_force"]
    model = load_privileged_adapter(tmp_path / "priv")
    assert model.hidden_names == ("full_force",)
    with pytest.raises(InputFileError):
        load_adapter(tmp_path / "priv")  # not loadable as the plain adapter
    with pytest.raises(InputFileError, match="not a privileged"):
        load_privileged_adapter(tmp_path / "plain")
    resumed = train_privileged_adapter(
        data,
        tmp_path / "priv",
        TrainConfig(**{**cfg.__dict__, "steps": 122}),
        resume=True,
        progress=False,
    )
    assert resumed["step"] == 122


def test_eval_gives_the_policy_the_trials_hidden_parameters(hold_residuals, tmp_path) -> None:
    run = tmp_path / "priv"
    train_privileged_adapter(hold_residuals, run, TINY, SMALL, progress=False)
    policies = []
    result = evaluate(
        MethodRun(MethodName.PRIVILEGED, HoldBackbone(50), run),
        EvalSettings("pump_bottle", trials=1, seed=930, out=tmp_path / "trials", max_duration=1.0),
        on_trial=lambda o, p: policies.append(p),
    )
    assert result.method == "privileged-residual"
    ep = read_episode(result.outcomes[0].file, images=False)
    assert ep.complete and ep.header.source == "privileged-residual"
    policy = policies[0]
    assert isinstance(policy, PrivilegedPolicy)
    np.testing.assert_allclose(
        policy.hidden, [ep.header.hidden[n] for n in policy.privileged.hidden_names]
    )
    assert policy.encodes >= 1
    # Without the hidden parameters the policy refuses to run.
    task = TASKS.create("pump_bottle")
    bare = PrivilegedPolicy(
        HoldBackbone(50),
        load_privileged_adapter(run),
        tool=task.tool,
        visible={"bottle_x": 0.5, "bottle_y": 0.0},
        instruction=task.instruction,
        seed=0,
    )
    with pytest.raises(ConfigError, match="no hidden"):
        bare.reset(None)
    with pytest.raises(ConfigError, match="needs hidden"):
        bare.bind_hidden({"full_force": 40.0})


def test_privileged_commands(hold_residuals, tmp_path, capsys) -> None:
    run = tmp_path / "cli"
    args = ["train-privileged-adapter", str(hold_residuals), "--out", str(run), "--steps", "2"]
    assert main([*args, "--quiet"]) == 0
    assert "PRIVILEGED" in capsys.readouterr().out
    both = ["eval", "--task", "pump_bottle", "--backbone", "hold:50", "--trials", "1"]
    both += ["--privileged-adapter", str(run), "--expert-at-contact"]
    both += ["--out", str(tmp_path / "t"), "--json", str(tmp_path / "r.json")]
    assert main(both) == 2
    assert "at most one" in capsys.readouterr().err
    # Worker processes load the run themselves and still bind each trial's hidden draw.
    ok = ["eval", "--task", "pump_bottle", "--backbone", "hold:50", "--trials", "2"]
    ok += ["--privileged-adapter", str(run), "--workers", "2", "--limit", "0.5", "--seed", "970"]
    ok += ["--out", str(tmp_path / "t"), "--json", str(tmp_path / "r.json")]
    assert main(ok) == 0
    entry = json.loads((tmp_path / "r.json").read_text())[0]
    assert entry["method"] == "privileged-residual" and entry["trials"] == 2
