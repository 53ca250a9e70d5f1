"""``vtb teleop --device``'s refusals: one line naming the flag, exit 2, nothing written."""

from __future__ import annotations

import json

import pytest

from vtb.cli import main


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["--device", "joystick"], "keyboard, gamepad, spacemouse, or replay:FILE"),
        (["--device", "replay"], "replay needs a file"),
        (["--device", "replay:nowhere.mcap"], "nowhere.mcap is not a file"),
        (["--device", "keyboard:x"], "only replay takes a file"),
        (["--record", "out"], "--record does nothing without --device"),
        (["--device", "keyboard", "--calibrate"], "--calibrate is for --device gamepad"),
        (["--device", "spacemouse"], "--device spacemouse"),  # no library, or no device
        (["--device", "gamepad", "--max-duration", "0"], "--max-duration"),
    ],
)
def test_bad_device_flags_are_one_line(argv, says, capsys):
    assert main(["teleop", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and len(err.splitlines()) == 1


def test_an_existing_recording_is_refused_before_any_work(tmp_path, capsys):
    events = tmp_path / "input.jsonl"
    events.write_text(json.dumps({"t": 0.0, "velocity": [0] * 6, "grip": 0, "events": []}))
    out = tmp_path / "out"
    out.mkdir()
    existing = out / "pump_bottle_000000.mcap"
    existing.write_bytes(b"keep me")
    argv = ["teleop", "--device", f"replay:{events}", "--record", str(out)]
    assert main(argv) == 2
    assert "pump_bottle_000000.mcap" in capsys.readouterr().err
    assert existing.read_bytes() == b"keep me" and len(list(out.iterdir())) == 1
