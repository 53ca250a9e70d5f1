"""Drive ``vtb teleop --device keyboard`` in tmux from a key script, as a person would.

    python scripts/keys/drive.py scripts/keys/pump_press.keys -- vtb teleop --task pump_bottle \\
        --device keyboard

Script lines (``#`` comments):
  wait-for REGEX [TIMEOUT]        until the pane shows REGEX
  hold KEY SECONDS                KEY repeated at 30 Hz, as a held key repeats
  hold-until KEY REGEX [TIMEOUT] [steer]
                                  KEY repeated until the status line matches REGEX; with
                                  steer, a slow correction (Shift+w/s/a/d) instead whenever
                                  the status shows the tool more than 2 mm off the site in
                                  x or y, as a person watching it would
  press KEY                       one press (tmux names: Left, Right, Escape, or a letter)
  sleep SECONDS
  mark NAME                       print the wall time since the command started
  wait-exit [TIMEOUT]             until the command ends
It prints each mark and, at the end, the pane; exit 1 when a step timed out.
"""

from __future__ import annotations

import argparse
import re
import shlex
import subprocess
import sys
import time
import uuid
from pathlib import Path

REPEAT = 1.0 / 30.0
"""s between repeats of a held key (a usual terminal repeat rate)."""


class Pane:
    def __init__(self, command: list[str], width: int = 240) -> None:
        self.name = f"vtb-keys-{uuid.uuid4().hex[:8]}"
        shell = shlex.join(command) + "; echo EXITED $?; sleep 3600"
        subprocess.run(
            ["tmux", "new-session", "-d", "-s", self.name, "-x", str(width), "-y", "50", shell],
            check=True,
        )
        self.start = time.monotonic()

    def text(self) -> str:
        out = subprocess.run(
            ["tmux", "capture-pane", "-p", "-t", self.name], capture_output=True, text=True
        )
        return out.stdout

    def status(self) -> str:
        lines = [line for line in self.text().splitlines() if line.strip()]
        return lines[-1] if lines else ""

    def send(self, key: str) -> None:
        subprocess.run(["tmux", "send-keys", "-t", self.name, key], check=True)

    def close(self) -> None:
        subprocess.run(["tmux", "kill-session", "-t", self.name], capture_output=True)


STATUS_XY = re.compile(r"dx ([+-]\d+\.\d+) dy ([+-]\d+\.\d+)")
AIM = 0.002
"""m: a steering person corrects x or y when the tool is further than this off the site."""


def steer_key(status: str, key: str) -> str:
    """The slow correction the status line calls for, or ``key``."""
    match = STATUS_XY.search(status)
    if match is None:
        return key
    dx, dy = float(match[1]), float(match[2])
    if abs(dx) > AIM:
        return "W" if dx > 0 else "S"
    if abs(dy) > AIM:
        return "A" if dy > 0 else "D"
    return key


class Timeout(Exception):
    pass


def _until(check, timeout: float, what: str, step=None, pane: Pane | None = None) -> None:
    end = time.monotonic() + timeout
    while not check():
        if pane is not None and "EXITED" in pane.text():
            raise Timeout(f"the command ended while waiting for {what}")
        if time.monotonic() > end:
            raise Timeout(f"timed out after {timeout:g} s waiting for {what}")
        if step is not None:
            step()
        time.sleep(REPEAT)


def _step(op: str, args: list[str], pane: Pane, marks: dict[str, float], out) -> None:
    if op == "wait-for":
        pattern = re.compile(args[0])
        timeout = float(args[1]) if len(args) > 1 else 60
        _until(lambda: pattern.search(pane.text()), timeout, args[0], pane=pane)
    elif op == "hold":
        end = time.monotonic() + float(args[1])
        while time.monotonic() < end:
            pane.send(args[0])
            time.sleep(REPEAT)
    elif op == "hold-until":
        pattern = re.compile(args[1])
        timeout = float(args[2]) if len(args) > 2 else 60
        steer = len(args) > 3 and args[3] == "steer"
        key = args[0]

        def press() -> None:
            pane.send(steer_key(pane.status(), key) if steer else key)

        _until(lambda: pattern.search(pane.status()), timeout, args[1], step=press, pane=pane)
    elif op == "press":
        pane.send(args[0])
    elif op == "sleep":
        time.sleep(float(args[0]))
    elif op == "mark":
        marks[args[0]] = time.monotonic() - pane.start
        print(f"mark {args[0]}: {marks[args[0]]:.1f} s", file=out, flush=True)
    elif op == "wait-exit":
        _until(lambda: "EXITED" in pane.text(), float(args[0]) if args else 60, "the end")
    else:
        raise ValueError(f"unknown step {op!r}")


def run(script: Path, pane: Pane, out=sys.stdout) -> dict[str, float]:
    """Play ``script`` into ``pane``; returns the marks, s of wall time since the start."""
    marks: dict[str, float] = {}
    for raw in script.read_text().splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        op, *args = shlex.split(line)
        _step(op, args, pane, marks, out)
    return marks


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("script", type=Path, help="the .keys file")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- then the command to run")
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not args.script.is_file() or not command:
        print("drive.py: give a .keys file and -- COMMAND", file=sys.stderr)
        return 2
    pane = Pane(command)
    try:
        run(args.script, pane)
        code = 0
    except Timeout as exc:
        print(f"drive.py: {exc}", file=sys.stderr)
        code = 1
    finally:
        print(pane.text().rstrip())
        pane.close()
    return code


if __name__ == "__main__":
    sys.exit(main())
