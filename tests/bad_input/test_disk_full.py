"""A full disk (ENOSPC, a real one: a 512 kB tmpfs in a private mount namespace) while writing
a checkpoint, eval results or a report: one line, nothing partial that looks complete, what
was finished before kept. Skipped where ``unshare -rm`` is not allowed."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.bad_input.refusal import can_unshare


@pytest.mark.skipif(not can_unshare(), reason="needs unshare -rm to mount a small tmpfs")
def test_full_disk_gives_one_line_and_no_partial_output(fx, tmp_path) -> None:
    full, scratch = tmp_path / "full", tmp_path / "scratch"
    scratch.mkdir()
    entry = {"task": "pump_bottle", "method": "backbone", "trials": 1, "n_strict": 0}
    (scratch / "good.json").write_text(json.dumps([{**entry, "n_loose": 0}]))
    driver = "tests.bad_input.disk_full_driver"
    argv = ["unshare", "-rm", sys.executable, "-m", driver, str(full), str(fx.res), str(scratch)]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    cases = {c["case"]: c for c in map(json.loads, done.stdout.splitlines())}
    assert set(cases) == {"train-adapter", "eval", "report"}
    for case in cases.values():
        lines = case["err"].strip().splitlines()
        assert case["rc"] == 2 and len(lines) == 1, case
        assert "no space left on device" in lines[0] and "Traceback" not in case["err"], case
        assert not any(".tmp-" in f or f.endswith(".partial") for f in case["files"]), case
    # The run keeps its configuration, marked unfinished, and no checkpoint at all.
    assert "run/config.json" in cases["train-adapter"]["files"]
    assert not any(f.startswith("run/checkpoints/") for f in cases["train-adapter"]["files"])
    assert not any(f.startswith("run/latest") for f in cases["train-adapter"]["files"])
    # The eval stopped at its first trial, which stays recorded on the other disk.
    assert "e.json" not in cases["eval"]["files"] and "e.json.partial" in cases["eval"]["err"]
    assert sorted(p.name for p in (scratch / "trials").iterdir()) == [
        "flip_rocker_switch_000940_backbone.mcap",
        "flip_rocker_switch_backbone.eval_settings.json",  # what a --resume must match
    ]
    assert "t.md" not in cases["report"]["files"]
