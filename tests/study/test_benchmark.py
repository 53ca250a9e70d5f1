"""The study end to end at a toy scale: every stage runs and the tables appear."""

import json
from dataclasses import replace

import pytest

from core.errors import ConfigError
from study.benchmark import run_study
from study.methods.names import MethodName, correction_method
from study.methods.registry import DEFAULT_METHODS, STUDY_METHODS
from study.study_config import StudyConfig
from tests.study.tiny_study import tiny_study

CORRECTIONS = MethodName.CORRECTIONS


def test_tiny_study_writes_the_tables(tmp_path) -> None:
    cfg = tiny_study(("flip_rocker_switch",))
    lines: list[str] = []
    tables = run_study(tmp_path / "study", cfg, log=lines.append)
    text = tables.read_text()
    assert DEFAULT_METHODS == (
        "backbone",
        "vt-bridge",
        "vt-bridge-executed",
        "vla-touch-refiner",
        "privileged-residual",
        "expert-at-contact",
        "force-backbone",
    )
    assert STUDY_METHODS == (*DEFAULT_METHODS, "vt-bridge+corrections")  # optional: not by default
    for method in DEFAULT_METHODS:
        assert f"| {method} |" in text
    assert (tmp_path / "study/flip_rocker_switch/residuals_desired/hidden.json").is_file()
    assert (tmp_path / "study/flip_rocker_switch/backbone_force/vtb_backbone.json").is_file()
    assert "flip_rocker_switch" in text
    again = run_study(tmp_path / "study", cfg, log=lines.append)  # resumes: nothing to redo
    assert again.read_text() == text
    # The correction loop from the same study: every round's adapter is its own entry.
    loop = replace(cfg, methods=("vt-bridge", CORRECTIONS), correction_rounds=2)
    text = run_study(tmp_path / "study", replace(loop, correction_episodes=1)).read_text()
    for method in ("vt-bridge", correction_method(1), correction_method(2)):
        assert f"| {method} |" in text
    assert "| backbone |" not in text  # only what was asked
    # More trials later: the recorded one is read back and only the second runs.
    first = json.loads((tmp_path / "study/flip_rocker_switch/eval_backbone.json").read_text())
    run_study(tmp_path / "study", replace(cfg, methods=("backbone",), trials=2), log=lines.append)
    (entry,) = json.loads((tmp_path / "study/flip_rocker_switch/eval_backbone.json").read_text())
    assert entry["trials"] == 2
    assert entry["outcomes"][0] == first[0]["outcomes"][0]
    assert any("1 trials on record, 2 asked" in line for line in lines)
    assert any("backbone: 2 of 2 trials" in line for line in lines), "each trial is logged"


def test_correction_rollouts_stay_off_the_evaluation_seeds() -> None:
    with pytest.raises(ConfigError, match="evaluation seeds"):
        StudyConfig(methods=(CORRECTIONS,), correction_rounds=3, correction_episodes=20000)
    StudyConfig(methods=(CORRECTIONS,), correction_rounds=3, correction_episodes=20)
