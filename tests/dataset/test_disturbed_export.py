"""Disturbed demonstrations downstream: the export carries the disturbance as a column, and
both the action and the residual targets are the operator's command, never the disturbed one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.errors import ConfigError
from dataset.contact import ContactDetector
from dataset.export import export
from dataset.features import ACTION, DISTURBANCE, STATE, WRENCH
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualEpisode
from recorder.reader import read_episode
from teleop.disturbance.spec import parse_disturb
from tests.dataset.residuals.test_residuals import RampBackbone
from tests.fixtures_data import UNTIL_CONTACT
from tests.recorder.helpers import record_short


@pytest.fixture(scope="module")
def disturbed(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("disturbed")
    record_short(
        folder / "pump_bottle_000005.mcap",
        seed=5,
        config=UNTIL_CONTACT,
        disturb=parse_disturb("approach:0.015,press:0.5"),
    )
    return folder / "pump_bottle_000005.mcap"


def _columns(root: Path) -> dict[int, dict[str, np.ndarray]]:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/vtb", root=root, video_backend="pyav")
    out = {}
    for i in range(ds.meta.total_episodes):
        b = ds.meta.episodes[i]
        rows = ds.hf_dataset.select(range(b["dataset_from_index"], b["dataset_to_index"]))
        rows = rows.with_format("numpy")
        out[i] = {k: np.asarray(rows[k], dtype=float) for k in (STATE, ACTION, WRENCH, DISTURBANCE)}
    return out


def test_export_and_targets_keep_the_operators_command(disturbed, recordings, tmp_path) -> None:
    root = tmp_path / "ds"
    plain = recordings / "pump_bottle_000001.mcap"
    export([disturbed, plain], root, include_incomplete=True, log=lambda s: None, progress=False)
    columns = _columns(root)
    ep = read_episode(disturbed, images=False)
    assert ep.disturbance is not None and ep.disturbance_joints is not None
    np.testing.assert_allclose(columns[0][DISTURBANCE], ep.disturbance, atol=1e-7)
    assert not columns[1][DISTURBANCE].any()  # an undisturbed episode: zeros
    operator = np.column_stack([ep.leader_q, ep.gripper_command])
    np.testing.assert_allclose(columns[0][ACTION], operator, atol=1e-6)  # float32
    res = tmp_path / "res"
    build_residuals(
        root, RampBackbone(), res, ResidualConfig(latency=0), progress=False, log=lambda s: None
    )
    targets = ResidualEpisode.load(res / "episodes/000000.npz")
    state = columns[0][STATE]
    contact = ContactDetector()(columns[0][WRENCH])
    moved = np.abs(ep.disturbance_joints).max(axis=1) > 1e-4
    checked = 0
    for c in range(0, len(targets.start), 5):
        chunk = state[c] + 1e-3 * np.arange(50)[:, None]
        for k in range(0, 50, 7):
            f = c + k
            if f < len(state) and contact[f]:
                want = operator[f] - chunk[k]
                np.testing.assert_allclose(targets.targets[c, k], want, atol=1e-6)
                if moved[f]:
                    tracked = want[:7] + ep.disturbance_joints[f]
                    assert not np.allclose(targets.targets[c, k][:7], tracked, atol=1e-6)
                    checked += 1
    assert checked > 0


def test_appending_disturbed_demos_to_a_plain_dataset_is_refused(disturbed, exported) -> None:
    before = sorted(p.name for p in exported.rglob("*"))
    with pytest.raises(ConfigError, match="no disturbance column"):
        export([disturbed], exported, include_incomplete=True, log=lambda s: None, progress=False)
    assert sorted(p.name for p in exported.rglob("*")) == before
