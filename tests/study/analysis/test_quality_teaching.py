"""Quality against teaching: rank correlations with known answers, and the script end to end
on a tiny case (three one-episode pools and a made-up recipe table)."""

import json
import shutil
from pathlib import Path

import pytest

from study.analysis.quality_teaching import (
    DatasetQuality,
    correlate,
    parse_pool,
    permutation_p,
    ranks,
    spearman,
)
from study.analysis.result_loader import ResultEntry

SCRIPT_ROOT = Path(__file__).parents[3] / "scripts"


def test_ranks_spearman_and_the_exact_permutation_p() -> None:
    assert ranks([3.0, 1.0, 1.0, 2.0]).tolist() == [4.0, 1.5, 1.5, 3.0]
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert spearman([1, 2, 3], [5, 5, 5]) is None
    # Of the 24 orderings of 4 points, two reach |rho| = 1.
    assert permutation_p([1, 2, 3, 4], [1, 2, 3, 4]) == pytest.approx(2 / 24)
    assert permutation_p(list(range(9)), list(range(9))) is None  # beyond the exact test


def _quality(recipe: str, flagged: float) -> DatasetQuality:
    return DatasetQuality("pump_bottle", recipe, 10, {"flagged_share": flagged, "jerk": None})


def _entry(recipe: str, strict: int) -> ResultEntry:
    return ResultEntry(Path("x.json"), "pump_bottle", "vt-bridge", 20, strict, strict, (), recipe)


def test_correlate_pairs_pools_with_their_recipes() -> None:
    qualities = [_quality("a", 0.1), _quality("b", 0.2), _quality("c", 0.3), _quality("d", 0.4)]
    entries = [_entry("a", 18), _entry("b", 15), _entry("c", 9), _entry("d", 2)]
    entries.append(_entry("no-pool", 20))  # a recipe without recordings is left out
    found = {
        c.metric: c for c in correlate(qualities, entries) if c.metric in ("flagged_share", "jerk")
    }
    assert found["flagged_share"].n == 4
    assert found["flagged_share"].rho == pytest.approx(-1.0)
    assert found["flagged_share"].p == pytest.approx(2 / 24)
    assert found["jerk"].n == 0 and found["jerk"].rho is None


def test_parse_pool() -> None:
    assert parse_pool("pump_bottle:demos-50=data/p") == ("pump_bottle", "demos-50", Path("data/p"))
    with pytest.raises(Exception, match="TASK:RECIPE=FOLDER"):
        parse_pool("pump_bottle=data/p")


def test_the_script_on_a_tiny_case(recordings, tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(SCRIPT_ROOT))
    import quality_vs_teaching

    pools, entries = [], []
    for i, seed in enumerate((1, 2, 3)):
        folder = tmp_path / f"pool{seed}"
        folder.mkdir()
        shutil.copy(recordings / f"pump_bottle_00000{seed}.mcap", folder)
        pools += ["--pool", f"pump_bottle:demos-{seed}={folder}"]
        entries.append(
            dict(
                task="pump_bottle",
                method="backbone",
                trials=20,
                n_strict=5 * i,
                n_loose=5 * i,
                recipe=f"demos-{seed}",
            )
        )
    table = tmp_path / "recipes.json"
    table.write_text(json.dumps(entries))
    assert quality_vs_teaching.main([*pools, "--results", str(table)]) == 0
    out = capsys.readouterr().out
    assert "| pump_bottle | demos-1 | 1 |" in out
    assert "| peak_force | " in out and "n 3)" in out
    assert quality_vs_teaching.main(["--results", str(table)]) == 2
    assert "give at least one --pool" in capsys.readouterr().err
