"""Training on several residual sets at once, and from an existing adapter (--init)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from adapter.checkpoint import load_adapter
from adapter.config import AdapterConfig
from adapter.train import TrainConfig, train_adapter
from core.errors import ConfigError
from dataset.residuals.build import residual_stats
from dataset.residuals.store import ResidualDataset, ResidualEpisode
from dataset.residuals.union import open_residual_sets
from tests.bad_input.residual_fixture import synthetic_residuals

SMALL = AdapterConfig(d_model=32, heads=2, layers=1, feedforward=64, step_dim=16, hidden=64)
FAST = TrainConfig(
    steps=20, chunks_per_batch=4, steps_per_chunk=4, eval_every=10, checkpoint_every=10
)


def test_sets_are_numbered_in_order_and_stats_come_from_the_union(tmp_path) -> None:
    a = synthetic_residuals(tmp_path / "a", episodes=3, seed=1)
    b = synthetic_residuals(tmp_path / "b", episodes=2, seed=2)
    sets = open_residual_sets([a, b])
    assert sets.manifest["counts"]["episodes"] == 5
    data = ResidualDataset(sets)
    np.testing.assert_array_equal(
        data.episodes[3].chunks, ResidualEpisode.load(b / "episodes/000000.npz").chunks
    )
    every = [ResidualEpisode.load(f) for f in sets.files]
    assert sets.stats == residual_stats(every)
    one = json.loads((a / "stats.json").read_text())
    assert sets.stats["samples"] > one["samples"]


def test_incompatible_sets_are_refused(tmp_path) -> None:
    a = synthetic_residuals(tmp_path / "a", episodes=2)
    b = synthetic_residuals(tmp_path / "b", episodes=2)
    manifest = json.loads((b / "manifest.json").read_text())
    manifest["backbone"] = "hold:10"
    (b / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ConfigError, match="backbone"):
        open_residual_sets([a, b])
    with pytest.raises(ConfigError, match="backbone"):
        train_adapter([a, b], tmp_path / "run", FAST, SMALL, progress=False)
    assert not (tmp_path / "run").exists()


def test_init_starts_from_the_runs_weights_and_trains_on_both(tmp_path) -> None:
    demos = synthetic_residuals(tmp_path / "demos", episodes=3, seed=1)
    corrections = synthetic_residuals(tmp_path / "corr", episodes=2, seed=2)
    first = tmp_path / "first"
    train_adapter(demos, first, FAST, SMALL, progress=False)
    zero = TrainConfig(**{**FAST.__dict__, "steps": 1, "lr": 1e-12})
    again = tmp_path / "again"
    train_adapter([demos, corrections], again, zero, progress=False, init=first)
    before, after = load_adapter(first).state_dict(), load_adapter(again).state_dict()
    # One step at a negligible rate: the weights (and the normalisation buffers) are the init's.
    assert all(torch.allclose(before[k], after[k], atol=1e-6) for k in before)
    config = json.loads((again / "config.json").read_text())
    assert config["init"] == str(first)
    assert config["residuals"] == [str(demos), str(corrections)]
    assert config["adapter"]["d_model"] == SMALL.d_model  # the init's architecture
    fresh = tmp_path / "fresh"
    train_adapter([demos, corrections], fresh, zero, SMALL, progress=False)
    other = load_adapter(fresh).state_dict()
    assert not all(torch.allclose(before[k], other[k], atol=1e-6) for k in before)
