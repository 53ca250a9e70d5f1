"""Provenance: the recording id column survives lerobot-edit-dataset, so append still dedups."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from core.errors import InputFileError
from dataset.export import export
from dataset.features import RECORDING_ID
from dataset.sources import SOURCES_FILE, read_sources

ROOT = Path(__file__).parents[2]


def _export(inputs, root):
    return export(inputs, root, include_incomplete=True, log=lambda line: None, progress=False)


def test_append_after_lerobot_edit_dataset_adds_only_new_recordings(exported, recordings, tmp_path):
    assert [e.episode_id for e in read_sources(exported)] == [
        "pump_bottle_000001",
        "pump_bottle_000002",
    ]
    edited = tmp_path / "edited"
    args = [
        str(ROOT / ".venv/bin/lerobot-edit-dataset"),
        "--repo_id=local/vtb",
        f"--root={exported}",
        "--new_repo_id=local/edited",
        f"--new_root={edited}",
        "--operation.type=delete_episodes",
        "--operation.episode_indices=[0]",
    ]
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-3000:]
    assert not (edited / SOURCES_FILE).exists()  # lerobot drops our meta file
    info = json.loads((edited / "meta/info.json").read_text())
    assert info["total_episodes"] == 1 and RECORDING_ID in info["features"]
    kept = read_sources(edited)
    assert [(e.episode_index, e.episode_id, e.file) for e in kept] == [
        (0, "pump_bottle_000002", "")
    ]
    report = _export([recordings], edited)  # holds 1, 2 and 3; 2 is in the edited dataset
    assert sorted(report.added) == ["pump_bottle_000001", "pump_bottle_000003"]
    entries = read_sources(edited)
    assert [e.episode_index for e in entries] == [0, 1, 2]
    assert sorted(e.episode_id for e in entries) == [f"pump_bottle_00000{s}" for s in (1, 2, 3)]
    assert all(e.file.endswith(".mcap") for e in entries if e.episode_id != "pump_bottle_000002")
    assert _export([recordings], edited).added == []  # and again: nothing new


def test_sources_fall_back_to_the_listing_for_older_exports(exported, tmp_path) -> None:
    old = tmp_path / "old"
    shutil.copytree(exported, old)
    info_path = old / "meta/info.json"
    info = json.loads(info_path.read_text())
    del info["features"][RECORDING_ID]  # as written before the column existed
    info_path.write_text(json.dumps(info))
    assert [e.episode_id for e in read_sources(old)] == [
        e.episode_id for e in read_sources(exported)
    ]
    (old / SOURCES_FILE).unlink()
    with pytest.raises(InputFileError, match="not made by vtb export"):
        read_sources(old)
