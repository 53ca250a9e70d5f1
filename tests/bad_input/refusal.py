"""Drive ``vtb`` in-process and check a refusal: exit 2, one stderr line naming the culprit,
no traceback, inputs unchanged, no output left behind; and send a signal at a known moment."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from vtb.cli import main


def can_unshare() -> bool:
    """Whether this process may enter a private user and mount namespace (``unshare -rm``),
    where a test mounts a full or a read-only file system of its own."""
    if shutil.which("unshare") is None:
        return False
    return subprocess.run(["unshare", "-rm", "true"], capture_output=True).returncode == 0


def snapshot(*roots: Path) -> dict[str, str]:
    """Every file under ``roots`` (or the file itself) -> its SHA-1."""
    out = {}
    for root in roots:
        files = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        for p in files:
            out[str(p)] = hashlib.sha1(p.read_bytes()).hexdigest()
    return out


@dataclass(frozen=True)
class Case:
    """One bad input: the arguments, the text the error line must hold (the flag or the file)
    and the outputs that must not exist afterwards, each built from the fixtures ``fx``."""

    id: str
    argv: Callable[[object], list[str]]
    names: Callable[[object], str]
    absent: Callable[[object], list[Path]] = field(default=lambda fx: [])


def assert_refused(
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
    names: str,
    inputs: list[Path],
    absent: list[Path],
    code: int = 2,
) -> str:
    """Run ``vtb argv``; returns the one error line."""
    capsys.readouterr()
    before = snapshot(*inputs)
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == code, (rc, err)
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith(f"vtb {argv[0]}: "), lines
    assert names in lines[0], (names, lines[0])
    assert snapshot(*inputs) == before, "an input changed"
    for path in absent:
        assert not path.exists(), f"{path} was left behind"
    return lines[0]


@contextmanager
def signal_when(ready: Callable[[], bool], signum: int) -> Iterator[None]:
    """Send ``signum`` to this process once ``ready()`` holds (polled by a thread): the
    moment is set by the work's own progress, not by a clock. A suite started in the
    background by a non-interactive shell inherits SIGINT ignored (POSIX), and Python then
    installs no Ctrl-C handler: the test gives it one, as a terminal would."""
    stop = threading.Event()
    ignored = signum == signal.SIGINT and signal.getsignal(signum) == signal.SIG_IGN
    if ignored:
        signal.signal(signum, signal.default_int_handler)

    def watch() -> None:
        while not stop.is_set():
            if ready():
                os.kill(os.getpid(), signum)
                return
            time.sleep(0.005)

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
        if ignored:
            signal.signal(signum, signal.SIG_IGN)
