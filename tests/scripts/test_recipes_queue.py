"""The recipes' queue script: its help, and a refusal of a wrong stage before any work."""

from __future__ import annotations

import subprocess
from pathlib import Path

SCRIPT = Path(__file__).parents[2] / "scripts" / "recipes_queue.sh"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(SCRIPT), *args], capture_output=True, text=True, timeout=30)


def test_help_names_every_stage() -> None:
    done = _run("--help")
    assert done.returncode == 0 and done.stderr == ""
    for stage in ("dart", "scaling-100", "plain-50", "dagger", "scaling-25", "scaling-200"):
        assert stage in done.stdout


def test_a_wrong_stage_or_no_folder_is_refused_before_any_work(tmp_path: Path) -> None:
    out = tmp_path / "recipes"
    done = _run(str(out), "scaling-100", "scaling-50")
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip().splitlines() == [
        "recipes_queue.sh: unknown stage 'scaling-50'; known: dart scaling-100 plain-50 dagger "
        "scaling-25 scaling-200"
    ]
    assert not out.exists()
    assert _run().returncode == 2


def _dagger_stage_calls(tmp_path: Path, kept_tasks: tuple[str, ...]) -> list[str]:
    """The vtb calls of the dagger stage, run from ``tmp_path`` with a fake ``uv`` that only
    logs them (the real cells take hours)."""
    bin_dir, log = tmp_path / "bin", tmp_path / "calls.log"
    bin_dir.mkdir()
    fake = bin_dir / "uv"
    fake.write_text(f'#!/usr/bin/env bash\necho "${{@:3:3}}" >> {log}\n')
    fake.chmod(0o755)
    for task in kept_tasks:
        (tmp_path / "kept" / "dagger-operator" / task / "round_0").mkdir(parents=True)
    env = {"PATH": f"{bin_dir}:/usr/bin:/bin"}
    done = subprocess.run(
        ["bash", str(SCRIPT), "out", "dagger"],
        capture_output=True,
        text=True,
        timeout=30,
        cwd=tmp_path,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    return log.read_text().splitlines()


def test_a_kept_round_0_is_restored_by_the_loop_not_trained_again(tmp_path: Path) -> None:
    calls = _dagger_stage_calls(tmp_path, ("insert_plug",))
    assert calls == [
        "recipe --task pump_bottle",  # no kept round 0: trained first
        "dagger --labeller operator",
        "recipe --task pump_bottle",  # then its evaluations, read back
        "dagger --labeller operator",  # the plug's round 0 is kept: the loop restores it
        "recipe --task insert_plug",
    ]
