"""The report's statistics: Wilson intervals, the exact McNemar test, and their tables."""

import json
import math

import pytest

from core.errors import InputFileError
from study.analysis.report import load_results, render_report
from study.analysis.stats import Z95, mcnemar_exact, wilson_interval
from vtb.cli import main


def _wilson_by_roots(k: int, n: int) -> tuple[float, float]:
    """The Wilson bounds as the roots of (p_hat - p)^2 = z^2 p (1 - p) / n, solved for p."""
    p_hat, z2 = k / n, Z95**2
    a, b, c = 1 + z2 / n, -(2 * p_hat + z2 / n), p_hat**2
    root = math.sqrt(b * b - 4 * a * c)
    return (-b - root) / (2 * a), (-b + root) / (2 * a)


@pytest.mark.parametrize(("k", "n"), [(0, 10), (10, 10), (5, 10), (3, 7), (8, 20)])
def test_wilson_matches_the_closed_formula(k: int, n: int) -> None:
    ci = wilson_interval(k, n)
    low, high = _wilson_by_roots(k, n)
    assert ci.low == pytest.approx(max(low, 0.0), abs=1e-12)
    assert ci.high == pytest.approx(min(high, 1.0), abs=1e-12)
    assert 0.0 <= ci.low <= k / n <= ci.high <= 1.0


def test_wilson_known_values() -> None:
    assert wilson_interval(0, 10).low == 0.0 and wilson_interval(10, 10).high == 1.0
    assert wilson_interval(0, 10).high == pytest.approx(0.2775, abs=1e-4)  # z^2 / (n + z^2)
    ci = wilson_interval(8, 20)  # the textbook example, 0.219-0.613
    assert (round(ci.low, 3), round(ci.high, 3)) == (0.219, 0.613)
    five = wilson_interval(5, 10)
    assert five.low + five.high == pytest.approx(1.0)  # symmetric about 1/2
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_mcnemar_exact_p() -> None:
    assert mcnemar_exact(0, 5) == pytest.approx(0.0625)  # 2 * 0.5^5
    assert mcnemar_exact(5, 0) == pytest.approx(0.0625)
    assert mcnemar_exact(1, 6) == pytest.approx(2 * 8 / 128)
    assert mcnemar_exact(3, 3) == 1.0 and mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(0, 10) < mcnemar_exact(0, 5) < mcnemar_exact(1, 5)


def _entry(method: str, task: str, strict: list[int], loose: list[int], seed0=100) -> dict:
    outcomes = [
        {"seed": seed0 + i, "strict": bool(s), "loose": bool(s or lo)}
        for i, (s, lo) in enumerate(zip(strict, loose, strict=True))
    ]
    return {
        "task": task,
        "method": method,
        "trials": len(outcomes),
        "n_strict": sum(o["strict"] for o in outcomes),
        "n_loose": sum(o["loose"] for o in outcomes),
        "outcomes": outcomes,
    }


def _synthetic() -> list[dict]:
    base = _entry("backbone", "pump_bottle", [0] * 10, [1] * 5 + [0] * 5)
    # vt-bridge succeeds on 5 seeds where the backbone failed and fails nowhere it succeeded.
    vtb = _entry("vt-bridge", "pump_bottle", [1] * 5 + [0] * 5, [1] * 8 + [0] * 2)
    # The refiner shares only seeds 105-109 with the backbone and passes two of them.
    ref = _entry("refiner", "pump_bottle", [1, 1, 0, 0, 0], [1, 1, 0, 0, 0], seed0=105)
    plug = _entry("vt-bridge", "insert_plug", [0] * 4, [0] * 4)  # no backbone on the plug
    return [base, vtb, ref, plug]


def test_report_cells_and_paired_table() -> None:
    text = render_report(_synthetic())
    assert "Strict success rate" in text and "Loose success rate" in text
    assert "Conditional completion" in text
    ci = wilson_interval(5, 10)
    cell = f"50.0 (5/10, {100 * ci.low:.1f}-{100 * ci.high:.1f})"
    assert f"| vt-bridge | {cell} | 0.0 (0/4, 0.0-49.0) | 25.0 |" in text
    assert "| backbone | 0.0 (0/10, 0.0-27.8) | - | 0.0 |" in text
    assert "| backbone | 50.0 (5/10," in text  # loose
    assert "| vt-bridge | 62.5 (5/8," in text  # rho_sl keeps k/n
    paired = text[text.index("McNemar") :]
    assert "| vt-bridge | pump_bottle | 10 | 5 / 0 | 0.0625 | 3 / 0 | 0.25 |" in paired
    assert "| refiner | pump_bottle | 5 | 2 / 0 | 0.5 | 2 / 0 | 0.5 |" in paired
    assert "insert_plug" not in paired.split("Two-sided")[0]  # nothing to pair it with


def test_report_pairs_against_each_method_named(tmp_path, capsys) -> None:
    text = render_report(_synthetic(), against=("backbone", "vt-bridge"))
    against_vtb = text[text.index("### Paired against vt-bridge") :]
    assert "only method / only vt-bridge" in against_vtb
    assert "| refiner | pump_bottle | 5 | 2 / 0 | 0.5 | 0 / 1 | 1 |" in against_vtb
    assert "| backbone | pump_bottle | 10 | 0 / 5 | 0.0625 | 0 / 3 | 0.25 |" in against_vtb
    assert "### Paired against backbone" in text.split("### Paired against vt-bridge")[0]
    # A method with no results is refused, naming the ones given, and nothing is written.
    path, out = tmp_path / "r.json", tmp_path / "t.md"
    path.write_text(json.dumps(_synthetic()))
    assert main(["report", str(path), "--out", str(out), "--against", "vt-bridgee"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "vt-bridgee" in err[0] and "refiner" in err[0]
    assert not out.exists()


def test_report_without_outcomes_says_so() -> None:
    entries = _synthetic()[:2]
    for e in entries:
        del e["outcomes"]
    text = render_report(entries)
    assert "| vt-bridge | pump_bottle | 0 | 0 / 0 | - | 0 / 0 | - |" in text


def test_report_refuses_a_duplicate_entry(tmp_path, capsys) -> None:
    entries = _synthetic()
    one, two = tmp_path / "one.json", tmp_path / "two.json"
    one.write_text(json.dumps(entries[:2]))
    two.write_text(json.dumps([entries[1]]))  # vt-bridge/pump_bottle again
    assert len(load_results([one])) == 2
    with pytest.raises(InputFileError, match="given twice"):
        load_results([one, two])
    out = tmp_path / "t.md"
    assert main(["report", str(one), str(two), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(one) in err[0] and str(two) in err[0]
    assert "vt-bridge/pump_bottle" in err[0] and not out.exists()
    assert main(["report", str(one), "--out", str(out)]) == 0
    assert "McNemar" in out.read_text()


def test_report_refuses_bad_outcomes(tmp_path) -> None:
    entry = _synthetic()[0]
    entry["outcomes"][1]["seed"] = entry["outcomes"][0]["seed"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([entry]))
    with pytest.raises(InputFileError, match="seed given twice"):
        load_results([bad])
    del entry["outcomes"][0]["loose"]
    bad.write_text(json.dumps([entry]))
    with pytest.raises(InputFileError, match="seed, strict, loose"):
        load_results([bad])


def test_default_trials_per_cell_is_20() -> None:
    from study.study_config import StudyConfig
    from vtb.cli import build_parser

    assert StudyConfig().trials == 20
    argv = ["eval", "--task", "pump_bottle", "--backbone", "hold", "--out", "o", "--json", "j"]
    args = build_parser().parse_args(argv)
    assert args.trials == 20
