"""``vtb record``, ``vtb verify`` and ``vtb recover`` from the command line."""

from pathlib import Path

import numpy as np
import pytest

from recorder.reader import read_episode
from vtb.cli import main

ARGS = [
    "--task",
    "flip_rocker_switch",
    "--episodes",
    "2",
    "--seed",
    "40",
    "--camera-size",
    "64x48",
    "--quiet",
]


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory) -> tuple[Path, Path]:
    one = tmp_path_factory.mktemp("one")
    two = tmp_path_factory.mktemp("two")
    assert main(["record", *ARGS, "--out", str(one), "--workers", "1"]) == 0
    assert main(["record", *ARGS, "--out", str(two), "--workers", "2"]) == 0
    return one, two


def test_worker_count_does_not_change_the_episodes(two_runs) -> None:
    one, two = two_runs
    names = sorted(p.name for p in one.glob("*.mcap"))
    assert names == ["flip_rocker_switch_000040.mcap", "flip_rocker_switch_000041.mcap"]
    assert names == sorted(p.name for p in two.glob("*.mcap"))
    for name in names:
        a, b = read_episode(one / name, images=False), read_episode(two / name, images=False)
        assert np.array_equal(a.q, b.q) and np.array_equal(a.wrench_ext, b.wrench_ext)
        assert a.outcome == b.outcome


def test_record_refuses_existing_episodes(two_runs, capsys) -> None:
    one, _ = two_runs
    assert main(["record", *ARGS, "--out", str(one)]) == 2
    assert "already exists" in capsys.readouterr().err


def test_verify_passes_good_files_and_fails_bad_ones(two_runs, tmp_path, capsys) -> None:
    one, _ = two_runs
    assert main(["verify", str(one)]) == 0
    assert "2 of 2 files pass" in capsys.readouterr().out
    (tmp_path / "junk.mcap").write_bytes(b"not mcap at all" * 100)
    good = next(one.glob("*.mcap"))
    (tmp_path / "cut.mcap.partial").write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    assert main(["verify", str(tmp_path), str(good)]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "not an MCAP file" in out and "incomplete" in out
    assert main(["verify", str(tmp_path / "cut.mcap.partial"), "--allow-incomplete"]) == 0


def test_recover_writes_a_valid_file_once(two_runs, tmp_path, capsys) -> None:
    one, _ = two_runs
    good = next(one.glob("*.mcap"))
    cut = tmp_path / "cut.mcap.partial"
    cut.write_bytes(good.read_bytes()[: good.stat().st_size * 3 // 4])
    fixed = tmp_path / "fixed.mcap"
    assert main(["recover", str(cut), "-o", str(fixed)]) == 0
    assert len(read_episode(fixed, images=False)) > 0
    assert main(["recover", str(cut), "-o", str(fixed)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert main(["recover", str(tmp_path / "nothing.mcap"), "-o", str(tmp_path / "x.mcap")]) == 2
