"""A LeRobot root is checked whole before work: each damage (a half parquet file, a missing
video, columns unlike the features, frames unlike the count) is refused by every command that
reads a root, with one line naming the file; the root stays as it was, nothing is written."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.bad_input.refusal import assert_refused


def _half(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _first(root: Path, pattern: str) -> Path:
    return sorted(root.glob(pattern))[0]


def _info(root: Path, change: Callable[[dict], None]) -> Path:
    path = root / "meta/info.json"
    info = json.loads(path.read_text())
    change(info)
    path.write_text(json.dumps(info))
    return path


DAMAGES: dict[str, Callable[[Path], Path]] = {
    "half-data-parquet": lambda r: (_half(p := _first(r, "data/*/*.parquet")), p)[1],
    "half-episode-index": lambda r: (_half(p := _first(r, "meta/episodes/*/*.parquet")), p)[1],
    "half-tasks-parquet": lambda r: (_half(r / "meta/tasks.parquet"), r / "meta/tasks.parquet")[1],
    "missing-video": lambda r: ((p := _first(r, "videos/*/*/*.mp4")).unlink(), p)[1],
    "feature-not-in-data": lambda r: (
        _info(
            r,
            lambda i: i["features"].setdefault("extra.feature", {"dtype": "float32", "shape": [1]}),
        )
        and _first(r, "data/*/*.parquet")
    ),
    "frames-disagree": lambda r: (
        _info(r, lambda i: i.update(total_frames=i["total_frames"] + 7)) and r / "data"
    ),
    "no-data": lambda r: (shutil.rmtree(r / "data"), r / "data")[1],
}
"""Each damage -> the path the refusal must name."""


def _commands(root: Path, tmp: Path, recording: Path) -> dict[str, list[str]]:
    return {
        "residuals": [
            *("residuals", str(root), "--backbone", "hold:50", "--out", str(tmp / "res")),
        ],
        "train-backbone": ["train-backbone", str(root), "--out", str(tmp / "bb"), "--quiet"],
        "view": ["view", "--dataset", str(root), "--save", str(tmp / "v.rrd")],
        "export-append": [
            *("export", str(recording), "--out", str(root), "--include-incomplete", "--quiet"),
        ],
    }


@pytest.mark.parametrize("command", ["residuals", "train-backbone", "view", "export-append"])
@pytest.mark.parametrize("damage", DAMAGES)
def test_a_damaged_root_is_refused_before_work(
    exported, recordings, damage, command, tmp_path, capsys
) -> None:
    root = tmp_path / "root"
    shutil.copytree(exported, root)
    named = DAMAGES[damage](root)
    out = tmp_path / "out"
    out.mkdir()
    argv = _commands(root, out, recordings / "pump_bottle_000003.mcap")[command]
    line = assert_refused(capsys, argv, str(named), [root], [])
    assert "Traceback" not in line and "hub" not in line
    assert not any(out.iterdir()), "an output was left behind"
