"""The backbones' table and the two-pool protocol, on small entry files written here and read
back through the real loader (``vtb report --backbones``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from core.errors import ConfigError, InputFileError
from study.analysis.report import load_results, write_report
from study.analysis.stats import mcnemar_exact
from study.analysis.two_pools import Verdict, in_pool, pool_of, pool_rows
from study.recipes.cost import RecipeCost
from vtb.cli import main

DISTURB = "disturb-approach0.0075+press0.3-50"
DISTURB_2 = "disturb-approach0.0075+press0.3-seed3000-50"
COST = RecipeCost(demo_seconds=600.0, episodes=50).to_dict()


def _entry(
    recipe: str,
    method: str,
    wins: list[bool],
    policy: str | None = "act",
    task: str = "pump_bottle",
    **extra,
) -> dict:
    outcomes = [
        {"seed": 100000 + i, "strict": w, "loose": True, "duration": 1.0, **extra.get("o", {})}
        for i, w in enumerate(wins)
    ]
    entry = {
        "task": task,
        "method": method,
        "trials": len(wins),
        "n_strict": sum(wins),
        "n_loose": len(wins),
        "outcomes": outcomes,
        "recipe": recipe,
        "cost": COST,
    }
    if policy is not None:
        entry["policy"] = policy
    if "backbone" in extra:
        entry["backbone"] = extra["backbone"]
    return entry


def _files(tmp_path: Path, entries: list[dict]) -> list[Path]:
    """One file per entry, in a new folder under ``tmp_path``."""
    folder = tmp_path / f"set{len(list(tmp_path.glob('set*')))}"
    folder.mkdir()
    paths = []
    for i, e in enumerate(entries):
        path = folder / f"{i}_{e.get('recipe')}_{e.get('policy')}_{e['method']}.json"
        path.write_text(json.dumps([e]))
        paths.append(path)
    return paths


def _wins(won: int, lost: int, both: int, neither: int) -> tuple[list[bool], list[bool]]:
    """(method, backbone) outcomes on shared seeds with these discordant and concordant pairs."""
    method = [True] * won + [False] * lost + [True] * both + [False] * neither
    base = [False] * won + [True] * lost + [True] * both + [False] * neither
    return method, base


def _rows(tmp_path: Path, entries: list[dict]):
    return pool_rows(load_results(_files(tmp_path, entries)))


def test_pool_names_round_trip() -> None:
    assert pool_of(DISTURB_2) == (DISTURB, 3000)
    assert pool_of(DISTURB) == (DISTURB, 1000)
    assert pool_of("demos-seed3000-50") == ("demos-50", 3000)
    assert (
        in_pool("demos-50", 3000) == "demos-seed3000-50" and in_pool("demos-50", 1000) == "demos-50"
    )


def test_a_claim_stands_when_the_pooled_test_is_significant_and_both_pools_agree(tmp_path) -> None:
    entries = []
    for recipe in (DISTURB, DISTURB_2):
        method, base = _wins(6, 0, 10, 4)
        entries += [_entry(recipe, "vt-bridge", method), _entry(recipe, "backbone", base)]
    (row,) = [r for r in _rows(tmp_path, entries) if r.method == "vt-bridge"]
    assert row.family == DISTURB and row.pools == ((1000, 16, 20), (3000, 16, 20))
    assert row.pooled == (32, 40) and row.won_lost == (12, 0)
    assert row.p == pytest.approx(mcnemar_exact(12, 0)) and row.p < 0.05
    assert row.verdict is Verdict.SHOWN and row.claim == "VT-Bridge lifts this backbone"


def test_pools_that_disagree_show_nothing_even_when_pooled_p_is_small(tmp_path) -> None:
    one_method, one_base = _wins(12, 0, 4, 4)
    two_method, two_base = _wins(1, 2, 10, 7)
    entries = [
        _entry(DISTURB, "vt-bridge", one_method),
        _entry(DISTURB, "backbone", one_base),
        _entry(DISTURB_2, "vt-bridge", two_method),
        _entry(DISTURB_2, "backbone", two_base),
    ]
    (row,) = [r for r in _rows(tmp_path, entries) if r.method == "vt-bridge"]
    assert row.paired == ((1000, 12, 0), (3000, 1, 2))
    assert row.p < 0.05  # pooled 13/2: significant, but pool 2 points the other way
    assert row.verdict is Verdict.NOT_SHOWN and row.claim is None
    out = tmp_path / "report.md"
    write_report(_files(tmp_path, entries), out, backbones=True)
    assert "not shown (pools disagree)" in out.read_text()


def test_a_significant_single_pool_is_one_pool(tmp_path) -> None:
    method, base = _wins(9, 0, 10, 1)
    rows = _rows(
        tmp_path, [_entry(DISTURB, "vt-bridge", method), _entry(DISTURB, "backbone", base)]
    )
    (row,) = [r for r in rows if r.method == "vt-bridge"]
    assert row.p < 0.01 and row.verdict is Verdict.ONE_POOL
    (plain,) = [r for r in rows if r.method == "backbone"]
    assert plain.against == "demos-50" and plain.verdict is Verdict.ONE_POOL  # no plain pool


def test_disturbed_data_is_compared_with_plain_data_of_the_same_pool(tmp_path) -> None:
    entries = []
    for disturbed, plain in ((DISTURB, "demos-50"), (DISTURB_2, "demos-seed3000-50")):
        better, worse = _wins(7, 0, 8, 5)
        entries += [_entry(disturbed, "backbone", better), _entry(plain, "backbone", worse)]
    rows = _rows(tmp_path, entries)
    (row,) = [r for r in rows if r.family == DISTURB]
    assert row.paired == ((1000, 7, 0), (3000, 7, 0)) and row.verdict is Verdict.SHOWN
    assert row.claim == "disturbed data lifts this backbone"
    (plain,) = [r for r in rows if r.family == "demos-50"]
    assert plain.verdict is Verdict.NO_CLAIM and plain.pools == ((1000, 8, 20), (3000, 8, 20))
    # A round of DAgger is no demonstration count: its backbone makes no claim of its data.
    (dagger,) = _rows(tmp_path, [_entry("dagger-operator-r1", "backbone", better)])
    assert dagger.against is None and dagger.verdict is Verdict.NO_CLAIM


def test_each_policy_pairs_with_its_own_backbone_and_pools_stay_apart(tmp_path) -> None:
    method, base = _wins(6, 0, 10, 4)
    entries = [
        _entry(DISTURB, "vt-bridge", method, "diffusion"),
        _entry(DISTURB, "backbone", base, "diffusion"),
        _entry(DISTURB, "backbone", method, None),  # before the field: ACT's
        _entry(DISTURB_2, "vt-bridge", method, "diffusion"),
    ]
    rows = _rows(tmp_path, entries)
    (diffusion,) = [r for r in rows if r.policy == "diffusion" and r.method == "vt-bridge"]
    # Pool 2 has no diffusion backbone entry: only pool 1 is paired, so one pool.
    assert diffusion.paired == ((1000, 6, 0),) and diffusion.verdict is Verdict.ONE_POOL
    assert {(r.policy, r.method) for r in rows} == {
        ("act", "backbone"), ("diffusion", "backbone"), ("diffusion", "vt-bridge")
    }  # fmt: skip


def test_the_backbone_table_has_rows_per_policy_and_method_and_costs(tmp_path) -> None:
    method, base = _wins(6, 0, 10, 4)
    timing = {"chunk_seconds": 0.04, "added_seconds": 0.002}
    facts = {"parameters": 1_130_000, "train_seconds": 600.0}
    entries = [
        _entry(DISTURB, "backbone", base, "act"),  # an old entry: no costs recorded
        _entry(DISTURB, "vt-bridge", method, "act"),
        _entry(DISTURB, "backbone", base, "diffusion", backbone=facts, o=timing),
        _entry(DISTURB, "vt-bridge", method, "diffusion", backbone=facts, o=timing),
        _entry(DISTURB, "vla-touch-refiner", base, "diffusion", task="insert_plug"),
    ]
    out = tmp_path / "backbones.md"
    main(["report", "--backbones", *map(str, _files(tmp_path, entries)), "--out", str(out)])
    text = out.read_text()
    lines = text.splitlines()
    head = next(line for line in lines if line.startswith("| backbone | method |"))
    assert head.split(" | ")[2:4] == ["pump_bottle", "insert_plug"] and "Average" in head
    rows = [line for line in lines if line.startswith(("| act |", "| diffusion |"))]
    assert [r.split(" | ")[1] for r in rows[:5]] == [
        "backbone", "vt-bridge", "backbone", "vla-touch-refiner", "vt-bridge"
    ]  # fmt: skip
    assert "16/20 (58-92); 6/0, p=0.031" in rows[4]  # paired with the diffusion backbone
    assert "no seeds shared" not in text  # the refiner's plug has no backbone: no test
    act_cost, diffusion_cost = rows[-2], rows[-1]
    assert act_cost == "| act | n/a | n/a | n/a | n/a | n/a |"
    assert diffusion_cost == "| diffusion | 1.13M | 10.0 min (1 run) | 40.0 ms | n/a | 2.0 ms |"
    assert "Two pools" in text


def test_two_policies_of_one_recipe_load_but_a_duplicate_and_bad_fields_do_not(tmp_path) -> None:
    act = _entry(DISTURB, "backbone", [True])
    diffusion = _entry(DISTURB, "backbone", [True], "diffusion")
    assert [e["policy"] for e in load_results(_files(tmp_path, [act, diffusion]))] == [
        "act", "diffusion"
    ]  # fmt: skip
    with pytest.raises(InputFileError, match="given twice"):
        load_results(_files(tmp_path, [act, {**act, "policy": "act"}]))
    with pytest.raises(
        InputFileError, match='policy "pi0" is unknown; known: act, diffusion, smolvla'
    ):
        load_results(_files(tmp_path, [{**act, "policy": "pi0"}]))
    with pytest.raises(InputFileError, match="backbone has unknown flops; known: parameters"):
        load_results(_files(tmp_path, [{**act, "backbone": {"flops": 1}}]))
    bad = {**act, "outcomes": [{**act["outcomes"][0], "chunk_seconds": -1}]}
    with pytest.raises(InputFileError, match=r"outcomes\[0\].chunk_seconds must be a number"):
        load_results(_files(tmp_path, [bad]))


def test_backbones_needs_recipe_entries_and_refuses_the_study_flags(tmp_path) -> None:
    plain = {k: v for k, v in _entry(DISTURB, "backbone", [True]).items() if k != "recipe"}
    with pytest.raises(ConfigError, match="none of the 1 entries names a recipe"):
        write_report(_files(tmp_path, [plain]), tmp_path / "r.md", backbones=True)
    with pytest.raises(ConfigError, match="no --against"):
        write_report(
            _files(tmp_path, [_entry(DISTURB, "backbone", [True])]),
            tmp_path / "r.md",
            ("backbone",),
            backbones=True,
        )
    assert not (tmp_path / "r.md").exists()


def test_the_recipes_table_keeps_each_policy_apart(tmp_path) -> None:
    method, base = _wins(6, 0, 10, 4)
    entries = [_entry(DISTURB, "backbone", base), _entry(DISTURB, "backbone", method, "diffusion")]
    out = tmp_path / "recipes.md"
    write_report(_files(tmp_path, entries), out)
    act, diffusion = out.read_text().split("## Backbone policy: diffusion")
    assert "10/20" in act and "16/20" not in act
    assert "16/20" in diffusion and "10/20" not in diffusion
