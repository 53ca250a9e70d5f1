"""Residual datasets: alignment on a synthetic backbone, zero off contact, modes and spaces."""

import json

import numpy as np
import pytest

from core.errors import OutputExistsError
from dataset.backbone import Backbone
from dataset.contact import ContactDetector
from dataset.features import ACTION, STATE, WRENCH
from dataset.residuals.build import build_residuals
from dataset.residuals.choices import Space, Target
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualDataset, ResidualEpisode
from vtb.cli import main


class RampBackbone(Backbone):
    """Known chunk: the observed state plus k * 1e-3 rad on every dimension at step k."""

    horizon = 50

    @property
    def id(self) -> str:
        return "test:ramp"

    @property
    def input_keys(self) -> frozenset[str]:
        return frozenset({STATE})

    def predict_chunk(self, observation) -> np.ndarray:
        state = np.asarray(observation[STATE], dtype=float)
        return state + 1e-3 * np.arange(self.horizon)[:, None]


def _frames(root):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/vtb", root=root, video_backend="pyav")
    b = ds.meta.episodes[0]
    rows = ds.hf_dataset.select(range(b["dataset_from_index"], b["dataset_to_index"]))
    rows = rows.with_format("numpy")
    return {k: np.asarray(rows[k], dtype=float) for k in (STATE, ACTION, WRENCH)}


@pytest.fixture(scope="module")
def joint_desired(exported, tmp_path_factory):
    out = tmp_path_factory.mktemp("res") / "joint_desired"
    build_residuals(
        exported,
        RampBackbone(),
        out,
        ResidualConfig(latency=2),
        progress=False,
        log=lambda line: None,
    )
    return out


def test_targets_are_exactly_desired_minus_chunk(exported, joint_desired) -> None:
    frames = _frames(exported)
    ep = ResidualEpisode.load(joint_desired / "episodes/000000.npz")
    n = len(frames[STATE])
    contact = ContactDetector()(frames[WRENCH])
    assert np.array_equal(ep.contact, contact) and contact.any() and (~contact).any()
    for c in (0, 10, len(ep.start) // 2, len(ep.start) - 1):
        t = c  # stride 1: chunk c is predicted at frame c
        chunk = frames[STATE][t] + 1e-3 * np.arange(50)[:, None]
        assert np.allclose(ep.chunks[c], chunk)
        for k in range(50):
            f = t + 2 + k  # latency 2
            if f >= n:
                assert np.isnan(ep.targets[c, k]).all()
            elif contact[f]:
                assert np.allclose(ep.targets[c, k], frames[ACTION][f] - chunk[k], atol=1e-12)
            else:
                assert np.array_equal(ep.targets[c, k], np.zeros(8))


def test_loader_windows_and_manifest(joint_desired) -> None:
    data = ResidualDataset(joint_desired)
    manifest = json.loads((joint_desired / "manifest.json").read_text())
    assert manifest["backbone"] == "test:ramp" and manifest["target"] == "desired"
    assert manifest["counts"]["samples"] == len(data) > 0
    stats = json.loads((joint_desired / "stats.json").read_text())
    assert len(stats["target_abs_p99_contact"]) == 8 and stats["contact_samples"] > 0
    first = data[0]
    assert first["chunk"].shape == (50, 8) and first["forces"].shape == (50, 7)
    ep = data.episodes[0]
    window = ep.window(3, 50)
    assert np.array_equal(window[:47], np.repeat(ep.forces[:1], 47, axis=0))  # padded
    assert np.array_equal(window[47:], ep.forces[1:4])
    off = [s for s in (data[i] for i in range(0, len(data), 97)) if not s["contact"]]
    assert off and all(float(s["target"].abs().sum()) == 0.0 for s in off)
    split = ResidualDataset(joint_desired, episodes=[1])
    assert set(split.index[:, 0]) == {1}


def test_executed_mode_and_cartesian_space(exported, tmp_path) -> None:
    frames = _frames(exported)
    contact = ContactDetector()(frames[WRENCH])
    out = tmp_path / "exe"
    build_residuals(
        exported,
        RampBackbone(),
        out,
        ResidualConfig(target=Target.EXECUTED),
        progress=False,
        log=lambda line: None,
    )
    ep = ResidualEpisode.load(out / "episodes/000000.npz")
    f = int(np.argmax(contact))
    executed = np.concatenate([frames[STATE][f, :7], frames[ACTION][f, 7:]])
    assert np.allclose(ep.targets[f, 0], executed - ep.chunks[f, 0])
    cart = tmp_path / "cart"
    build_residuals(
        exported,
        RampBackbone(),
        cart,
        ResidualConfig(space=Space.CARTESIAN),
        progress=False,
        log=lambda line: None,
    )
    ce = ResidualEpisode.load(cart / "episodes/000000.npz")
    assert ce.chunks.shape[-1] == 7 and ce.forces.shape[-1] == 6
    assert np.abs(ce.chunks[..., 3:6]).max() < 0.5  # rotation relative to home stays small
    with pytest.raises(OutputExistsError):
        build_residuals(exported, RampBackbone(), cart, ResidualConfig(), progress=False)


def test_residuals_command_with_the_hold_backbone(exported, tmp_path, capsys) -> None:
    out = tmp_path / "hold"
    assert (
        main(["residuals", str(exported), "--backbone", "hold:50", "--out", str(out), "--quiet"])
        == 0
    )
    assert "samples" in capsys.readouterr().out
    assert (
        main(["residuals", str(exported), "--backbone", "nope:1", "--out", str(tmp_path / "x")])
        == 2
    )
    assert "unknown backbone kind 'nope'" in capsys.readouterr().err
    assert (
        main(["residuals", str(tmp_path), "--backbone", "hold", "--out", str(tmp_path / "y")]) == 2
    )
    assert "not a LeRobot dataset" in capsys.readouterr().err
