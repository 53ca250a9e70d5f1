"""Run ``vtb`` commands against a full disk; started by ``test_disk_full.py`` inside a private
mount namespace (``unshare -rm``), where it mounts a small tmpfs at FULL.

Usage: python -m tests.bad_input.disk_full_driver FULL RES SCRATCH
Prints one JSON line per case: exit code, stderr, files left on the full disk.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import os
import subprocess
import sys
from pathlib import Path


def _files(full: Path) -> list[str]:
    return sorted(str(p.relative_to(full)) for p in full.rglob("*") if p.name != "filler")


def _fill(full: Path) -> None:
    """Use up the rest of the disk."""
    fd = os.open(full / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        while True:
            os.write(fd, b"\0" * 4096)
    except OSError as exc:
        assert exc.errno == errno.ENOSPC, exc
    finally:
        os.close(fd)


def run() -> None:
    full, res, scratch = map(Path, sys.argv[1:4])
    full.mkdir(exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=512k", "tmpfs", str(full)], check=True)
    from vtb.cli import main

    eval_args = ["eval", "--task", "flip_rocker_switch", "--backbone", "hold:50", "--trials", "2"]
    eval_args += ["--seed", "940", "--limit", "0.2", "--out", str(scratch / "trials")]
    cases = {
        # config.json fits in 512 kB; the first checkpoint (4 MB of weights) does not
        "train-adapter": ["train-adapter", str(res), "--out", str(full / "run"), "--steps", "2"],
        "eval": [*eval_args, "--json", str(full / "e.json")],
        "report": ["report", str(scratch / "good.json"), "--out", str(full / "t.md")],
    }
    for name, argv in cases.items():
        if name == "eval":
            _fill(full)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main([*argv, "--quiet"] if name == "train-adapter" else argv)
        print(json.dumps({"case": name, "rc": rc, "err": err.getvalue(), "files": _files(full)}))


if __name__ == "__main__":
    run()
