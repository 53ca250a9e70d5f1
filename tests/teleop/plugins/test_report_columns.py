"""A task from a plugin gets its own column in ``vtb report``'s tables, after the paper's."""

from __future__ import annotations

from study.analysis.report import render_report
from study.analysis.task_columns import task_columns


def _entry(method: str, task: str, strict: list[bool]) -> dict:
    outcomes = [{"seed": 100000 + i, "strict": s, "loose": s} for i, s in enumerate(strict)]
    n = sum(strict)
    return {
        "task": task,
        "method": method,
        "trials": len(strict),
        "n_strict": n,
        "n_loose": n,
        "outcomes": outcomes,
    }


def test_columns_keep_the_papers_order_then_the_others_by_name() -> None:
    order = ("pump_bottle", "insert_plug")
    assert task_columns(["touch_latch", "insert_plug", "a_task", "pump_bottle"], order) == [
        "pump_bottle",
        "insert_plug",
        "a_task",
        "touch_latch",
    ]


def test_a_fifth_task_has_its_own_column_and_pairing() -> None:
    entries = [
        _entry("backbone", "touch_latch", [True, False]),
        _entry("vt-bridge", "touch_latch", [True, True]),
        _entry("backbone", "pump_bottle", [False, False]),
    ]
    text = render_report(entries)
    assert "| Method | pump_bottle | touch_latch | Average |" in text
    assert "50.0 (1/2" in text and "100.0 (2/2" in text
    assert "touch_latch" in text.split("### Paired against backbone")[1]
