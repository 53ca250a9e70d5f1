"""The recipes' table on synthetic results: cells, paired tests and the cost columns."""

from __future__ import annotations

import pytest

from study.analysis.recipe_table import previous_in_family, render_recipes
from study.analysis.stats import mcnemar_exact
from study.recipes.cost import RecipeCost


def _entry(recipe: str, method: str, wins: list[bool], cost: RecipeCost) -> dict:
    outcomes = [
        {"seed": 100000 + i, "strict": w, "loose": True, "duration": 1.0, "file": f"t{i}.mcap"}
        for i, w in enumerate(wins)
    ]
    return {
        "task": "insert_plug",
        "method": method,
        "trials": len(wins),
        "n_strict": sum(wins),
        "n_loose": len(wins),
        "outcomes": outcomes,
        "recipe": recipe,
        "cost": cost.to_dict(),
    }


def test_cells_pair_each_recipe_with_the_same_method_at_the_baseline() -> None:
    plain = RecipeCost(demo_seconds=600.0, episodes=50, thrown_away=2)
    more = RecipeCost(demo_seconds=2400.0, episodes=200, thrown_away=5)
    base = [True] * 5 + [False] * 15
    better = [True] * 14 + [False] * 6  # wins 9 seeds the baseline lost, loses none
    text = render_recipes(
        [
            _entry("demos-50", "vt-bridge", base, plain),
            _entry("demos-200", "vt-bridge", better, more),
            _entry("demos-50", "backbone", better, plain),
        ]
    )
    row = next(line for line in text.splitlines() if line.startswith("| demos-200 | vt-bridge"))
    assert "14/20" in row and "9/0" in row and f"p={mcnemar_exact(9, 0):.2g}" in row
    plain_row = next(line for line in text.splitlines() if line.startswith("| demos-50 | vt-b"))
    first = plain_row.split("|")[3]
    assert "5/20" in first and "p=" not in first.split(";")[0]  # not paired with itself
    # ...but with its own recipe's backbone: 0 seeds only it won, 9 only the backbone won.
    assert f"vs its backbone 0/9, p={mcnemar_exact(0, 9):.2g}" in first
    cost_row = next(line for line in text.splitlines() if line.startswith("| demos-200 | insert"))
    cells = [c.strip() for c in cost_row.strip("|").split("|")]
    assert cells[2:6] == ["2400", "0", "0", "5"]
    assert float(cells[6]) == pytest.approx(2400 / 3600, abs=0.005)
    assert float(cells[7]) == 70  # the best method's strict rate
    assert float(cells[8]) == pytest.approx(70 / (2400 / 3600), abs=0.5)
    # The baseline's best is the backbone's 14/20 over 600 s.
    base_cost = next(line for line in text.splitlines() if line.startswith("| demos-50 | insert"))
    assert base_cost.split("|")[-2].strip() == f"{70 / (600 / 3600):.0f}"


def test_entries_without_a_recipe_are_left_out() -> None:
    entry = _entry("demos-50", "backbone", [True], RecipeCost(demo_seconds=10.0))
    del entry["recipe"]
    assert "| demos-50" not in render_recipes([entry])


def test_recipes_are_ordered_by_count_and_plain_ones_get_a_scaling_table() -> None:
    cost = RecipeCost(demo_seconds=60.0)
    names = ["dagger-operator-r2", "demos-200", "demos-25", "dagger-operator-r1", "demos-50"]
    names += ["disturb-press0.3-50", "demos-100"]
    entries = [_entry(n, "backbone", [True, False], cost) for n in names]
    text = render_recipes([*entries, _entry("demos-50", "vt-bridge", [True], cost)])
    order = [line.split("|")[1].strip() for line in text.splitlines() if "| backbone |" in line]
    expected = ["demos-50", "demos-25", "demos-100", "demos-200"]
    expected += ["dagger-operator-r1", "dagger-operator-r2", "disturb-press0.3-50"]
    assert order[: len(expected)] == expected
    scaling = text.split("### Strict success by number of plain demonstrations")[1]
    head = next(line for line in scaling.splitlines() if line.startswith("| task"))
    assert head == "| task | method | 25 | 50 | 100 | 200 |"
    row = next(line for line in scaling.splitlines() if line.startswith("| insert_plug"))
    assert row.count("1/2") == 4 and "disturb" not in scaling.split("###")[0]
    assert "| vt-bridge |" not in scaling.split("###")[0], "a method at one count has no row"


def test_one_plain_count_gets_no_scaling_table() -> None:
    cost = RecipeCost(demo_seconds=60.0)
    entries = [_entry(n, "backbone", [True], cost) for n in ("demos-50", "disturb-press0.3-50")]
    assert "number of plain demonstrations" not in render_recipes(entries)


def test_each_round_is_also_paired_with_the_round_before_in_its_family() -> None:
    cost = RecipeCost(demo_seconds=60.0)
    first = [True] * 4 + [False] * 16
    second = [True] * 12 + [False] * 8  # 8 seeds won over round 1, none lost
    third = [True] * 10 + [False] * 10  # 2 seeds lost to round 2
    text = render_recipes(
        [
            _entry("demos-50", "vt-bridge", first, cost),
            _entry("dagger-operator-r1", "vt-bridge", first, cost),
            _entry("dagger-operator-r2", "vt-bridge", second, cost),
            _entry("dagger-operator-r3", "vt-bridge", third, cost),
            _entry("demos-100", "vt-bridge", second, cost),
            _entry("demos-200", "vt-bridge", third, cost),
        ]
    )

    def row(recipe: str) -> str:
        return next(line for line in text.splitlines() if line.startswith(f"| {recipe} |"))

    assert f"vs dagger-operator-r1 8/0, p={mcnemar_exact(8, 0):.2g}" in row("dagger-operator-r2")
    assert f"vs dagger-operator-r2 0/2, p={mcnemar_exact(0, 2):.2g}" in row("dagger-operator-r3")
    assert f"vs demos-100 0/2, p={mcnemar_exact(0, 2):.2g}" in row("demos-200")
    # The step before round 1 and demos-100 is the baseline, paired already.
    for recipe in ("dagger-operator-r1", "demos-100", "demos-50"):
        assert "; vs " not in row(recipe)


def test_the_step_before_is_found_by_count_within_the_family_only() -> None:
    recipes = ["demos-50", "demos-25", "demos-200", "demos-100", "dagger-operator-r2"]
    recipes += ["dagger-operator-r1", "disturb-press0.3-50"]
    assert previous_in_family("demos-200", recipes) == "demos-100"
    assert previous_in_family("demos-100", recipes) is None  # the baseline
    assert previous_in_family("demos-25", recipes) is None
    assert previous_in_family("dagger-operator-r2", recipes) == "dagger-operator-r1"
    assert previous_in_family("disturb-press0.3-50", recipes) is None
    assert previous_in_family("demos-200", ["demos-200", "demos-25"]) == "demos-25"
