"""Interrupted work is kept: SIGTERM or SIGINT during training saves a checkpoint of the steps
done, marks the run unfinished (evaluation refuses it) and ``--resume`` continues from that
step; an interrupted eval keeps its finished trials in ``X.json.partial`` and resumes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from adapter.checkpoint import load_adapter
from core.partial import partial_path
from core.run.run_folder import latest_checkpoint
from core.run.run_status import run_status
from tests.bad_input.refusal import signal_when
from vtb.cli import main


def _one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _train(cmd: str, fx, run, *extra: str) -> list[str]:
    return [cmd, str(fx.res), "--out", str(run), "--quiet", *extra]


def _interrupt_and_resume(cmd: str, signum: int, fx, tmp_path, capsys) -> None:
    run = tmp_path / "run"
    with signal_when(lambda: (run / "config.json").exists(), signum):
        rc = main(_train(cmd, fx, run, "--steps", "100000"))
    line = _one_line(capsys.readouterr().err)
    assert rc == 128 + signum
    assert signal.Signals(signum).name in line and str(run) in line and "--resume" in line
    status = run_status(run)
    assert not status.finished and status.steps_planned == 100000
    folder = latest_checkpoint(run)
    assert folder.name == f"step_{status.steps_done:07d}"
    assert not list((run / "checkpoints").glob("*.partial"))
    assert json.loads((run / "config.json").read_text())["status"]["finished"] is False
    done = status.steps_done
    assert main(_train(cmd, fx, run, "--resume", "--steps", str(done + 2))) == 0
    assert f"resuming from step {done} of {done + 2}" in capsys.readouterr().out
    assert run_status(run).finished and run_status(run).steps_done == done + 2


def test_sigterm_during_train_adapter_keeps_a_checkpoint(fx, tmp_path, capsys) -> None:
    _interrupt_and_resume("train-adapter", signal.SIGTERM, fx, tmp_path, capsys)
    load_adapter(tmp_path / "run")  # the resumed run loads


def test_sigint_during_train_refiner_keeps_a_checkpoint(fx, tmp_path, capsys) -> None:
    _interrupt_and_resume("train-refiner", signal.SIGINT, fx, tmp_path, capsys)


def test_unfinished_run_is_evaluated_only_when_allowed(fx, tmp_path, capsys) -> None:
    config = json.loads((fx.unfinished / "config.json").read_text())
    assert config["status"]["finished"] is False
    argv = ["eval", "--task", "pump_bottle", "--backbone", "hold:50", "--adapter"]
    argv += [str(fx.unfinished), "--trials", "1", "--limit", "0.2", "--seed", "930"]
    argv += ["--out", str(tmp_path / "t"), "--json", str(tmp_path / "e.json")]
    assert main(argv) == 2
    assert "--allow-unfinished" in _one_line(capsys.readouterr().err)
    assert main([*argv, "--allow-unfinished"]) == 0
    assert json.loads((tmp_path / "e.json").read_text())[0]["trials"] == 1


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_interrupted_eval_keeps_its_trials_and_resumes(tmp_path, capsys) -> None:
    out, path = tmp_path / "trials", tmp_path / "e.json"
    partial = tmp_path / "e.json.partial"
    # Enough trials and time after the first one that the signal lands mid-run on a fast,
    # idle machine too (the watcher polls every 5 ms).
    argv = ["eval", "--task", "flip_rocker_switch", "--backbone", "hold:50", "--trials", "5"]
    argv += ["--seed", "920", "--limit", "2.0", "--out", str(out), "--json", str(path)]
    # A suite started in the background by a non-interactive shell inherits SIGINT ignored
    # (POSIX), and so would the child: give it Ctrl-C's default, as a terminal would.
    proc = subprocess.Popen(
        [sys.executable, "-m", "vtb.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
    try:
        while not partial.exists() and proc.poll() is None:
            time.sleep(0.005)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    line = _one_line(err)
    assert proc.returncode == 130 and str(partial) in line and "--resume" in line
    assert not path.exists()  # nothing that looks complete
    kept = json.loads(partial.read_text())[0]
    assert kept["unfinished"]["trials_planned"] == 5 and 1 <= kept["trials"] < 5
    assert kept["unfinished"]["settings"]["--task"] == "flip_rocker_switch"  # --resume checks it
    assert main(["report", str(partial), "--out", str(tmp_path / "t.md")]) == 2
    assert "unfinished" in _one_line(capsys.readouterr().err)
    assert main(argv) == 2  # the partial results are not overwritten without --resume
    assert str(partial) in _one_line(capsys.readouterr().err)
    assert main([*argv, "--resume"]) == 0
    final = json.loads(path.read_text())
    assert not partial.exists() and not list(out.glob("*.partial"))
    assert [o["seed"] for o in final[0]["outcomes"]] == [920, 921, 922, 923, 924]
    assert final[0]["outcomes"][: kept["trials"]] == kept["outcomes"]
    assert set(final[0]) == set(kept) - {"unfinished"}


FORWARDER = """
import signal, subprocess, sys, time
child = subprocess.Popen(sys.argv[1:])
def forward(signum, frame):
    time.sleep(0.1)
    child.send_signal(signum)
signal.signal(signal.SIGTERM, forward)
sys.exit(child.wait())
"""
"""A parent that forwards SIGTERM to its child a moment later, as ``uv run`` does (sent at the
same instant, the kernel would merge the two into one pending signal)."""


def test_sigterm_to_a_real_process_group(fx, tmp_path) -> None:
    """The same through the operating system, as a session's end or ``kill -- -PGID`` sends it:
    ``vtb`` under a forwarding parent, the whole group sent one SIGTERM, so ``vtb`` gets it
    twice within milliseconds. It is one request: the checkpoint is still written."""
    run = tmp_path / "run"
    argv = [sys.executable, "-m", "vtb.cli", *_train("train-adapter", fx, run, "--steps", "99999")]
    proc = subprocess.Popen(
        [sys.executable, "-c", FORWARDER, *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        while not (run / "config.json").exists() and proc.poll() is None:
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert "SIGTERM" in _one_line(err) and "at once" not in err
    assert latest_checkpoint(run) is not None and not run_status(run).finished


def test_an_eval_stops_on_a_signal_once_the_trial_under_way_is_kept(tmp_path, capsys) -> None:
    """A signal mid-trial lets that trial finish and be kept, then stops: nothing of it is
    cut, and no signal lands inside a binding call (where it surfaces as a TypeError)."""
    out, path = tmp_path / "trials", tmp_path / "e.json"
    argv = ["eval", "--task", "flip_rocker_switch", "--backbone", "hold:50", "--trials", "3"]
    argv += ["--seed", "930", "--limit", "1.0", "--out", str(out), "--json", str(path)]
    first = out / "flip_rocker_switch_000930_backbone.mcap.partial"
    with signal_when(first.exists, signal.SIGINT):
        assert main(argv) == 130
    assert "1 of 3 trials kept" in _one_line(capsys.readouterr().err)
    assert not list(out.glob("*.partial"))
    assert [p.name for p in out.glob("*.mcap")] == ["flip_rocker_switch_000930_backbone.mcap"]
    assert json.loads(partial_path(path).read_text())[0]["trials"] == 1
