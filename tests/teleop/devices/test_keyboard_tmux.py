"""The keyboard path in a real terminal (tmux): the status line updates as keys move the hand,
and the arrow keys discard and keep episodes."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
import time
import uuid

import pytest

STATUS = re.compile(
    r"pump_bottle \| \S+ +\| site dx \S+ dy \S+ dz ([+-]\d\.\d+) m .* t +(\d+\.\d) s"
)


class Tmux:
    def __init__(self, command: list[str]) -> None:
        self.name = f"vtb-test-{uuid.uuid4().hex[:8]}"
        shell = shlex.join(command) + "; echo EXITED $?; sleep 600"
        subprocess.run(
            ["tmux", "new-session", "-d", "-s", self.name, "-x", "250", "-y", "50", shell],
            check=True,
        )

    def text(self) -> str:
        return subprocess.run(
            ["tmux", "capture-pane", "-p", "-t", self.name], capture_output=True, text=True
        ).stdout

    def send(self, *keys: str) -> None:
        subprocess.run(["tmux", "send-keys", "-t", self.name, *keys], check=True)

    def wait(self, pattern: str, timeout: float = 60.0) -> re.Match:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            text = self.text()
            match = re.search(pattern, text)
            if match:
                return match
            if "EXITED" in text and "EXITED" not in pattern:
                break
            time.sleep(0.1)
        pytest.fail(f"tmux pane never showed {pattern!r}:\n{self.text()}")

    def close(self) -> None:
        subprocess.run(["tmux", "kill-session", "-t", self.name], capture_output=True)


@pytest.fixture
def pane(tmp_path):
    if shutil.which("tmux") is None:
        pytest.skip("tmux is not installed (.ci/run installs it)")
    command = [
        sys.executable,
        "-m",
        "vtb.cli",
        "teleop",
        "--task",
        "pump_bottle",
        "--device",
        "keyboard",
        "--record",
        str(tmp_path / "out"),
        "--max-duration",
        "60",
    ]
    pane = Tmux(command)
    yield pane
    pane.close()


def _status(pane: Tmux) -> tuple[float, float]:
    match = pane.wait(STATUS.pattern)
    return float(match[1]), float(match[2])


def test_keys_move_the_hand_and_the_arrows_discard_and_keep(pane, tmp_path):
    pane.wait(r"keys \(hold to repeat")  # the key map is printed first
    dz0, t0 = _status(pane)
    for _ in range(15):  # x held for half a second: the hand goes down
        pane.send("x")
        time.sleep(1 / 30)
    time.sleep(0.5)
    dz1, t1 = _status(pane)
    assert t1 > t0 and dz1 > dz0 + 0.005  # the tool is lower: closer to the site below it
    pane.send("Left")
    pane.wait(r"seed 0: .*: discarded")
    out = tmp_path / "out"
    assert not (out / "pump_bottle_000000.mcap").exists()
    _status(pane)  # the same seed again
    pane.send("Right")
    pane.wait(r"EXITED 0", timeout=30)
    assert "1 episodes kept" in pane.text()
    assert sorted(p.name for p in out.iterdir()) == ["pump_bottle_000000.mcap"]


def test_ctrl_c_keeps_what_was_recorded_as_a_partial(pane, tmp_path):
    _status(pane)
    pane.send("C-c")
    pane.wait(r"EXITED 130", timeout=30)
    assert "interrupted" in pane.text()
    out = tmp_path / "out"
    assert [p.name for p in out.iterdir()] == ["pump_bottle_000000.mcap.partial"]
