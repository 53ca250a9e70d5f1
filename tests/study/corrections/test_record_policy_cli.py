"""``vtb record-policy``'s closing line, for shared control and for shadow labels."""

from __future__ import annotations

from pathlib import Path

import pytest

from recorder.reader import read_episode
from vtb.cli import main

RUN = ["record-policy", "--policy", "hold:50", "--limit", "0.3", "--camera-size", "32x24"]


@pytest.mark.parametrize(
    ("flags", "said"),
    [([], "0 interventions"), (["--labeller", "operator"], "labelled in shadow")],
)
def test_a_run_ends_with_its_summary_and_exit_zero(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], said: str
) -> None:
    out = tmp_path / "rp"
    assert main([*RUN, *flags, "--out", str(out)]) == 0
    assert said in capsys.readouterr().out.splitlines()[-1]
    (path,) = out.glob("*.mcap")
    assert (read_episode(path, images=False).label is not None) == bool(flags)
