"""Degenerate data and the small messages: a correction round with nothing corrected skips
its training (and a rerun does the same), a residual set with no sample is refused, a file
too large for the limit is named, ``--quiet`` prints nothing, an export without progress
draws no library bar, a reader that goes away ends a command quietly, and
``record-policy --resume`` reruns its own interrupted episode."""

from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.bad_input.refusal import assert_refused, signal_when, snapshot
from tests.study.corrections.test_dagger import _demo_adapter
from vtb.cli import main

ROOT = Path(__file__).parents[2]
SIGPIPE_EXIT = 128 + signal.SIGPIPE


def test_a_round_with_nothing_corrected_skips_its_training(tmp_path, capsys) -> None:
    out, adapter = tmp_path / "loop", _demo_adapter(tmp_path)
    argv = [
        *("dagger", "--backbone", "hold:50", "--adapter", str(adapter), "--episodes", "1"),
        *("--limit", "0.3", "--camera-size", "32x24", "--passive-weight", "0", "--steps", "2"),
        *("--out", str(out), "--quiet"),
    ]
    before = snapshot(adapter)
    for attempt in ("first", "rerun"):
        capsys.readouterr()
        assert main(argv) == 0, attempt
        captured = capsys.readouterr()
        assert "Traceback" not in captured.err and "Map" not in captured.err, captured.err
        skipped = [line for line in captured.out.splitlines() if "training skipped" in line]
        assert len(skipped) == 1, captured.out
        assert "no sample kept" in skipped[0] and str(adapter) in skipped[0]
        assert not (out / "round_1/residuals").exists() and not (out / "round_1/adapter").exists()
        (row,) = json.loads((out / "dagger.json").read_text())["rounds"]
        assert row["adapter"] == str(adapter) and "skipped" in row
    assert snapshot(adapter) == before


def test_a_residual_set_with_no_sample_is_refused(rollouts, tmp_path, capsys) -> None:
    out = tmp_path / "res"
    argv = ["residuals", str(rollouts.root), "--backbone", "hold:50", "--out", str(out), "--quiet"]
    line = assert_refused(
        capsys, [*argv, "--passive-weight", "0"], str(rollouts.root), [rollouts.root], [out]
    )
    assert "no sample kept" in line
    assert not any(tmp_path.iterdir())


def _limited(nbytes: int):
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, resource.RLIM_INFINITY))

    return limit


def test_a_file_size_limit_names_the_file(rollouts, tmp_path) -> None:
    root = tmp_path / "root"
    shutil.copytree(rollouts.root, root)
    before = snapshot(root)
    largest = max(p.stat().st_size for p in root.rglob("*") if p.is_file())
    argv = [sys.executable, "-m", "vtb.cli", "export", str(rollouts.second), "--out", str(root)]
    done = subprocess.run(
        [*argv, "--include-incomplete", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
        preexec_fn=_limited(largest // 2),  # Python ignores SIGXFSZ: the write fails EFBIG
    )
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr[-3000:]
    assert "cannot write (File too large)" in lines[0] and "Traceback" not in done.stderr
    assert "Errno" not in lines[0] and "[(" not in lines[0]
    assert lines[0].startswith(f"vtb export: error: {tmp_path}/.root.export-")
    assert snapshot(root) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["root"], "a work folder was left"


def test_quiet_append_prints_nothing(rollouts, tmp_path, capsys) -> None:
    root = tmp_path / "root"
    shutil.copytree(rollouts.root, root)
    capsys.readouterr()
    argv = ["export", str(rollouts.second), "--out", str(root), "--include-incomplete"]
    assert main([*argv, "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == "", captured


def test_an_export_without_progress_draws_no_bar_of_lerobots(rollouts, tmp_path, capsys) -> None:
    from dataset.export import export

    root = tmp_path / "root"
    shutil.copytree(rollouts.root, root)
    capsys.readouterr()
    report = export([rollouts.second], root, include_incomplete=True, progress=False)
    captured = capsys.readouterr()
    assert "Map" not in captured.err and "examples/s" not in captured.err, captured.err[-2000:]
    assert len(report.added) == 1


class _GoneReader:
    """A stdout whose reader closed the pipe: every write fails as it would (EPIPE)."""

    def __init__(self, fd: int) -> None:
        self.fd = fd

    def write(self, text: str) -> int:
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self) -> None:
        raise BrokenPipeError(32, "Broken pipe")

    def fileno(self) -> int:
        return self.fd


def _printing_commands(rollouts, tmp: Path) -> dict[str, list[str]]:
    good = tmp / "good.json"
    entry = {"task": "pump_bottle", "method": "backbone", "trials": 1, "n_strict": 0}
    good.write_text(json.dumps([{**entry, "n_loose": 0}]))
    return {
        "tasks": ["tasks"],
        "verify": ["verify", str(rollouts.first)],
        "report": ["report", str(good), "--out", str(tmp / "t.md")],
        "recover": ["recover", str(rollouts.first), "--output", str(tmp / "r.mcap")],
    }


@pytest.mark.parametrize("command", ["tasks", "verify", "report", "recover"])
def test_every_printing_command_ends_quietly_when_its_reader_goes(
    rollouts, command, tmp_path, capsys, monkeypatch
) -> None:
    argv = _printing_commands(rollouts, tmp_path)[command]
    with open(tmp_path / "stdout", "w") as sink:
        monkeypatch.setattr(sys, "stdout", _GoneReader(sink.fileno()))
        capsys.readouterr()
        rc = main(argv)
        monkeypatch.undo()
    assert rc == SIGPIPE_EXIT and capsys.readouterr().err == ""


def test_vtb_tasks_into_a_closed_pipe_is_quiet() -> None:
    read, write = os.pipe()
    os.close(read)  # the reader is gone before the first line
    try:
        done = subprocess.run(
            [sys.executable, "-m", "vtb.cli", "tasks"],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
            cwd=ROOT,
        )
    finally:
        os.close(write)
    assert done.stderr == "" and done.returncode in (0, SIGPIPE_EXIT), done


def test_record_policy_resume_after_a_real_interruption(tmp_path, capsys) -> None:
    out = tmp_path / "rp"
    argv = [
        *("record-policy", "--policy", "hold:50", "--episodes", "2", "--limit", "0.3"),
        *("--camera-size", "32x24", "--out", str(out)),
    ]
    partial = out / "pump_bottle_000000.mcap.partial"
    with signal_when(partial.exists, signal.SIGINT):
        assert main(argv) == 130
    assert partial.exists() and not (out / "pump_bottle_000000.mcap").exists()
    capsys.readouterr()
    assert main([*argv, "--resume"]) == 0
    captured = capsys.readouterr()
    assert "recorded again" in captured.out and captured.err == ""
    assert sorted(p.name for p in out.iterdir()) == [
        "pump_bottle_000000.mcap",
        "pump_bottle_000001.mcap",
        "record_policy.json",
    ]
