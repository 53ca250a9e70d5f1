"""The README's first pipeline runs as written, on a tiny count, in an empty folder: every
output's parent folder is made (``data/lerobot/`` does not exist before ``vtb export``)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from vtb.cli import main

README = Path(__file__).resolve().parents[1] / "README.md"
TINY = {"--episodes": "1", "--workers": "1"}
"""The counts the test shrinks; the small cameras only make the episode render faster."""


def readme_commands() -> list[list[str]]:
    """The ``uv run vtb`` lines of the README's bash blocks, but the hours-long benchmark."""
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), re.S)
    lines = [line.split("#")[0].strip() for block in blocks for line in block.splitlines()]
    out = []
    for line in lines:
        words = shlex.split(line)
        if words[:3] == ["uv", "run", "vtb"] and words[3] not in ("demo", "benchmark"):
            out.append(words[3:])
    return out


def shrunk(argv: list[str]) -> list[str]:
    out = [
        TINY[prev] if prev in TINY else word
        for prev, word in zip(["", *argv[:-1]], argv, strict=True)
    ]
    return [*out, "--camera-size", "32x24", "--quiet"] if out[0] == "record" else out


def test_the_readme_pipeline_runs_as_written(tmp_path, monkeypatch, capsys):
    commands = readme_commands()
    assert [c[0] for c in commands] == ["record", "export", "view"], commands
    monkeypatch.chdir(tmp_path)
    for argv in commands:
        assert main(shrunk(argv)) == 0, (argv, capsys.readouterr().err)
    assert (tmp_path / "data/lerobot/plug/meta/info.json").is_file()
    assert (tmp_path / "plug.rrd").is_file()
