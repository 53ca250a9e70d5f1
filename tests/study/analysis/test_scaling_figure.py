"""The demonstration-scaling figure on synthetic recipe entries: drawn, refused before any
output is written, and reached from ``vtb report --scaling-figure``."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.image
import pytest

from core.errors import ConfigError, OutputExistsError
from study.analysis.scaling_figure import plot_scaling
from study.recipes.cost import RecipeCost
from tests.study.analysis.test_recipe_table import _entry
from vtb.cli import main


def _entries(recipes: list[str]) -> list[dict]:
    cost = RecipeCost(demo_seconds=60.0)
    wins = {"backbone": [True, False, False, False], "vt-bridge": [True, True, True, False]}
    entries = [_entry(r, m, w, cost) for r in recipes for m, w in wins.items()]
    for e in entries:  # each trial its own recording, as the loader requires
        for o in e["outcomes"]:
            o["file"] = f"{e['recipe']}_{e['method']}_{o['file']}"
    return entries


def test_the_figure_is_drawn_with_every_demo_recipe(tmp_path: Path) -> None:
    recipes = ["demos-25", "demos-50", "demos-100", "disturb-press0.3-50", "dagger-operator-r1"]
    out = plot_scaling(_entries(recipes), tmp_path / "scaling.png")
    image = matplotlib.image.imread(out)
    assert image.shape[0] > 100 and image.shape[1] > 100
    assert image[..., :3].std() > 0.01, "something is drawn"
    assert not (tmp_path / "scaling.png.partial").exists()
    with pytest.raises(OutputExistsError):
        plot_scaling(_entries(recipes), out)


def test_one_plain_count_or_another_format_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="have: demos-50, disturb-press0.3-50"):
        plot_scaling(_entries(["demos-50", "disturb-press0.3-50"]), tmp_path / "s.png")
    with pytest.raises(ConfigError, match=r"one of \.png, \.svg, \.pdf, not '\.txt'"):
        plot_scaling(_entries(["demos-25", "demos-50"]), tmp_path / "s.txt")
    assert list(tmp_path.iterdir()) == []


def test_report_writes_the_figure_beside_the_tables_or_neither(tmp_path: Path, capsys) -> None:
    good, short = tmp_path / "good.json", tmp_path / "short.json"
    good.write_text(json.dumps(_entries(["demos-25", "demos-50"])))
    short.write_text(json.dumps(_entries(["demos-50"])))
    md, png = tmp_path / "t.md", tmp_path / "s.png"
    assert main(["report", str(short), "--out", str(md), "--scaling-figure", str(png)]) == 2
    assert "two demonstration counts" in capsys.readouterr().err
    assert not md.exists() and not png.exists(), "no table written for a refused figure"
    assert main(["report", str(good), "--out", str(md), "--scaling-figure", str(png)]) == 0
    assert md.is_file() and png.is_file()
    assert "number of plain demonstrations" in md.read_text()
