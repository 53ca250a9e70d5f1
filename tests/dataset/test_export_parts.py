"""A new export written in parts side by side holds what a serial export holds: the same
episodes in the same order, the same rows, the same provenance, every video frame."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from dataset.export import export
from dataset.export_parts import MIN_PER_PART, split
from dataset.sources import read_sources
from tests.fixtures_data import UNTIL_CONTACT
from tests.recorder.helpers import record_short


def test_split_keeps_the_order_and_never_makes_a_part_too_small() -> None:
    paths = [Path(f"{i}.mcap") for i in range(7)]
    for workers in (1, 2, 3, 8):
        parts = split(paths, workers, least=2)
        assert [p for part in parts for p in part] == paths
        assert len(parts) <= workers and all(len(p) >= 2 for p in parts)
        assert max(map(len, parts)) - min(map(len, parts)) <= 1
    assert split(paths[:3], 2, least=2) == [paths[:3]]
    assert split(paths, 2) == [paths]  # fewer than MIN_PER_PART a part: one
    assert len(split(paths * 4, 2)) == 2 and MIN_PER_PART * 2 <= len(paths * 4)


@pytest.fixture(scope="module")
def four(recordings, tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("four")
    for seed in (1, 2, 3):
        name = f"pump_bottle_{seed:06d}.mcap"
        os.link(recordings / name, folder / name)
    record_short(folder / "pump_bottle_000004.mcap", seed=4, config=UNTIL_CONTACT)
    return folder


def _rows(root: Path):
    import pyarrow.parquet as pq

    files = sorted((root / "data").rglob("*.parquet"))
    return pq.read_table(files).to_pandas() if len(files) == 1 else None


def test_parts_hold_what_a_serial_export_holds(four, tmp_path, monkeypatch) -> None:
    monkeypatch.setattr("dataset.export_parts.MIN_PER_PART", 2)  # two parts of two
    quiet = dict(include_incomplete=True, log=lambda line: None, progress=False)
    one, two = tmp_path / "one", tmp_path / "two"
    serial = export([four], one, workers=1, **quiet)
    parallel = export([four], two, workers=2, **quiet)
    assert parallel.added == serial.added and parallel.frames == serial.frames
    assert [(e.episode_index, e.episode_id) for e in read_sources(two)] == [
        (e.episode_index, e.episode_id) for e in read_sources(one)
    ]
    a, b = _rows(one), _rows(two)
    assert list(a.columns) == list(b.columns) and len(a) == len(b) == serial.frames
    for column in ("episode_index", "frame_index", "index", "observation.state", "action"):
        assert np.array_equal(np.stack(a[column]), np.stack(b[column])), column
    info_a, info_b = (json.loads((r / "meta/info.json").read_text()) for r in (one, two))
    for key in ("total_episodes", "total_frames", "features", "fps"):
        assert info_a[key] == info_b[key], key
    stats_a, stats_b = (json.loads((r / "meta/stats.json").read_text()) for r in (one, two))
    assert np.allclose(stats_a["observation.state"]["mean"], stats_b["observation.state"]["mean"])

    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/vtb", root=two, video_backend="pyav")
    last = ds[len(ds) - 1]  # the last frame of the last part's last episode decodes
    assert last["observation.images.left"].shape[0] == 3
    assert not list(tmp_path.glob(".two.*"))  # the parts' folder is gone
