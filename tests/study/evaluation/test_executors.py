"""Trials under the process pool and under Ray give the same eval JSON (one local Ray)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from core.executors.ray_tasks import RayExecutor
from recorder.reader import read_episode
from vtb.cli import main


@pytest.fixture(scope="module")
def local_ray():
    executor = RayExecutor(workers=2)
    executor.connect()  # vtb eval --executor ray joins it (and leaves it running)
    yield
    executor.close()


def _eval(tmp_path: Path, kind: str, workers: int) -> list[dict]:
    out, result = tmp_path / kind, tmp_path / f"{kind}.json"
    args = ["eval", "--task", "flip_rocker_switch", "--backbone", "hold:50", "--trials", "2"]
    args += ["--seed", "970", "--workers", str(workers), "--limit", "1.0", "--executor", kind]
    assert main([*args, "--out", str(out), "--json", str(result)]) == 0
    entries = json.loads(result.read_text())
    for outcome in entries[0]["outcomes"]:
        # Stored relative to the JSON's folder; the trials' folder differs between the two.
        outcome["file"] = str((result.parent / outcome["file"]).relative_to(out))
        # Wall-time measurements of the run, not its results: present, and set aside here.
        assert outcome.pop("chunk_seconds") >= 0 and outcome.pop("added_seconds") >= 0
    return entries


def test_eval_gives_the_same_json_under_either_executor(local_ray, tmp_path) -> None:
    # The process executor's one worker runs here (its pool runs the same trial function; the
    # recorder's tests compare a pool of two with Ray); Ray runs two tasks at once.
    by_pool, by_ray = _eval(tmp_path, "process", 1), _eval(tmp_path, "ray", 2)
    assert by_ray == by_pool
    assert [o["seed"] for o in by_ray[0]["outcomes"]] == [970, 971]
    for outcome in by_ray[0]["outcomes"]:
        a = read_episode(tmp_path / "process" / outcome["file"], images=False)
        b = read_episode(tmp_path / "ray" / outcome["file"], images=False)
        assert b.complete and b.header.source == "backbone"
        for name in ("time", "q", "q_des", "wrench_ext", "tau_ext", "contact_wrench"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert not list((tmp_path / "ray").glob("*.partial"))
