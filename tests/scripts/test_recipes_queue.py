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
