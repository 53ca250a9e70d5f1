"""Export: features, values equal to the MCAP, lerobot loading and training, atomic append."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from core.errors import VtbError
from dataset import export_writer as export_module
from dataset.export import export
from dataset.features import ACTION, EFFORT, ENV_STATE, STATE, WRENCH
from dataset.sources import read_sources
from recorder.reader import read_episode

from .small_act import small_act


def _export(inputs, root, **kw):
    return export(
        inputs, root, include_incomplete=True, log=lambda line: None, progress=False, **kw
    )


def _load(root: Path, **kw):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset("local/vtb", root=root, video_backend="pyav", **kw)


def test_features_have_names_and_frames_match_the_mcap(exported, recordings) -> None:
    info = json.loads((exported / "meta/info.json").read_text())
    for key in (
        "observation.images.left",
        "observation.images.wrist",
        STATE,
        ENV_STATE,
        WRENCH,
        EFFORT,
        ACTION,
        "observation.ee_pose",
        "ee_pose_desired",
        "capture_time",
    ):
        assert info["features"][key]["names"], key
    assert info["fps"] == 30 and info["total_episodes"] == 2
    mcap = [read_episode(recordings / f"pump_bottle_{s:06d}.mcap", images=False) for s in (1, 2)]
    assert info["total_frames"] == sum(len(m) for m in mcap)


def test_values_equal_the_mcap(exported, recordings) -> None:
    ds = _load(exported)
    mcap = read_episode(recordings / "pump_bottle_000001.mcap", images=False)
    rows = [ds[i] for i in range(len(mcap))]
    state = torch.stack([r[STATE] for r in rows]).numpy()
    action = torch.stack([r[ACTION] for r in rows]).numpy()
    wrench = torch.stack([r[WRENCH] for r in rows]).numpy()
    assert np.allclose(state[:, :7], mcap.q[:, :7], atol=1e-6)
    assert np.allclose(action[:, :7], mcap.q_des, atol=1e-6)
    assert np.allclose(action[:, 7], mcap.gripper_command, atol=1e-7)
    assert np.allclose(wrench, mcap.wrench_ext, atol=1e-4)
    assert rows[0]["task"] == mcap.header.instruction
    assert rows[5]["observation.images.wrist"].shape == (3, 48, 64)


def test_action_chunks_and_lerobot_training(exported) -> None:
    ds = _load(exported, delta_timestamps={ACTION: [i / 30 for i in range(50)]})
    item = ds[int(ds.meta.episodes[0]["dataset_to_index"]) - 10]
    assert item[ACTION].shape == (50, 8) and item["action_is_pad"].shape == (50,)
    assert item["action_is_pad"].any()  # the chunk runs past the end of the short episode
    policy, pre, _ = small_act(exported)
    opt = torch.optim.AdamW(policy.parameters(), lr=1e-3)
    loader = torch.utils.data.DataLoader(ds, batch_size=8, shuffle=True)
    losses = []
    for _, batch in zip(range(4), loader, strict=False):
        loss, _ = policy.forward(pre(batch))
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    assert all(np.isfinite(losses))


def test_re_export_and_append_without_duplicates(exported, recordings, tmp_path) -> None:
    root = tmp_path / "root"
    _export([recordings / "pump_bottle_000001.mcap"], root)
    again = _export([recordings / "pump_bottle_000001.mcap"], root)
    assert again.added == [] and len(read_sources(root)) == 1
    more = _export([recordings], root)
    assert sorted(more.added) == ["pump_bottle_000002", "pump_bottle_000003"]
    ids = [e.episode_id for e in read_sources(root)]
    assert sorted(ids) == ["pump_bottle_000001", "pump_bottle_000002", "pump_bottle_000003"]
    assert _load(root).num_episodes == 3


def test_interrupted_export_leaves_root_as_it_was(exported, recordings, tmp_path, monkeypatch):
    root = tmp_path / "root"
    _export([recordings / "pump_bottle_000001.mcap"], root)
    before = {p.relative_to(root): p.stat().st_size for p in root.rglob("*") if p.is_file()}
    calls = []

    def crash(episode):
        calls.append(episode)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(episode)

    real = export_module.episode_frames
    monkeypatch.setattr(export_module, "episode_frames", crash)
    with pytest.raises(KeyboardInterrupt):
        _export([recordings], root)
    after = {p.relative_to(root): p.stat().st_size for p in root.rglob("*") if p.is_file()}
    assert after == before
    assert not list(tmp_path.glob(".root.*"))
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        _export([recordings], tmp_path / "fresh")  # a new root never appears half-built
    assert not (tmp_path / "fresh").exists()


def test_bad_input(recordings, tmp_path) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(VtbError, match="no episodes to export"):
        _export([empty], tmp_path / "a")
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    (mixed / "broken.mcap").write_bytes(b"garbage" * 50)
    good = recordings / "pump_bottle_000003.mcap"
    (mixed / good.name).write_bytes(good.read_bytes())
    lines: list[str] = []
    report = export(
        [mixed], tmp_path / "b", include_incomplete=True, log=lines.append, progress=False
    )
    assert report.added == ["pump_bottle_000003"]
    assert any("broken.mcap" in line and "not an MCAP file" in line for line in lines)


def test_failed_episodes_are_skipped_unless_asked(recordings, tmp_path) -> None:
    lines: list[str] = []
    with pytest.raises(VtbError) as refused:  # short recordings never reach strict success
        export([recordings], tmp_path / "c", log=lines.append, progress=False)
    # Nothing to export: the reasons go into the one error, not into separate lines.
    assert lines == []
    assert "failed episode" in str(refused.value) and "2 more files skipped" in str(refused.value)
