"""scripts/paired_sides.py pairs the committed before/after files seed by seed."""

from __future__ import annotations

from pathlib import Path

from .helpers import load_script

main = load_script("paired_sides").main

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_sides_pair_and_count(capsys) -> None:
    assert main([str(ROOT / "results/performance/validation"), "before", "after"]) == 0
    out = capsys.readouterr().out
    assert "| insert_plug | vt-bridge | 19/20 | 17/20 | 1 / 3 |" in out
    assert "| pump_bottle | backbone | 15/20 | 15/20 | 0 / 0 | 1 |" in out


def test_a_folder_without_pairs_is_refused(tmp_path, capsys) -> None:
    assert main([str(tmp_path), "before", "after"]) == 2
    assert "no TASK/before and TASK/after pairs" in capsys.readouterr().err
