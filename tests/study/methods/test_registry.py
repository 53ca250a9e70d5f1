"""The registry of study methods: one entry per name, refusals that list the options, no
import side effects, the command line's defaults from it, the committed results it names."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from core.errors import DuplicateNameError, UnknownNameError
from dataset.backbones.hold import HoldBackbone
from study.analysis.report import load_results
from study.methods.names import MethodName
from study.methods.registry import DEFAULT_METHODS, METHODS, STUDY_METHODS, MethodRegistry

RESULTS = Path(__file__).resolve().parents[3] / "results"


def test_every_name_has_one_entry_in_the_names_order() -> None:
    assert METHODS.names() == tuple(MethodName)
    for entry in METHODS:
        assert METHODS[entry.name] is entry and isinstance(entry.name, MethodName)
        assert entry.needs_run == (entry.run_flag is not None)


def test_the_study_trains_what_each_method_needs() -> None:
    assert MethodName.CHUNK_FORCE not in STUDY_METHODS
    assert MethodName.CORRECTIONS in STUDY_METHODS and MethodName.CORRECTIONS not in DEFAULT_METHODS
    for entry in METHODS:
        if entry.in_study and entry.needs_run:
            assert entry.study_run is not None, entry.name
    force = METHODS[MethodName.FORCE_BACKBONE]
    assert force.study_run is not None and force.backbone == force.study_run.folder


def test_a_duplicate_and_an_unknown_name_are_refused() -> None:
    entry = METHODS[MethodName.BACKBONE]
    with pytest.raises(DuplicateNameError, match="backbone"):
        MethodRegistry([entry, replace(entry)])
    with pytest.raises(UnknownNameError, match="known: backbone, expert-at-contact"):
        METHODS["refiner"]


def test_the_registry_loads_no_heavy_module() -> None:
    probe = (
        "import sys, study.methods.registry, study.evaluation.settings, study.study_config; "
        "print(sorted(m for m in ('torch', 'lerobot', 'mujoco', 'pinocchio', 'numba', 'ray') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["[]"]


@pytest.mark.parametrize(
    ("flags", "method"),
    [
        ([], MethodName.BACKBONE),
        (["--adapter", "RUN"], MethodName.VT_BRIDGE),
        (["--adapter", "RUN", "--force-update", "chunk"], MethodName.CHUNK_FORCE),
        (["--refiner", "RUN"], MethodName.REFINER),
        (["--privileged-adapter", "RUN"], MethodName.PRIVILEGED),
        (["--expert-at-contact"], MethodName.EXPERT_AT_CONTACT),
    ],
)
def test_vtb_eval_names_each_method_as_the_tables_do(flags, method) -> None:
    from study.cli import _eval_method
    from vtb.cli import build_parser

    base = ["eval", "--task", "pump_bottle", "--backbone", "hold", "--out", "o", "--json", "j"]
    args = build_parser().parse_args([*base, *flags])
    chosen = _eval_method(args, HoldBackbone())
    assert chosen.method is method and chosen.table_name == str(method)
    assert chosen.run == ("RUN" if flags and flags[0] != "--expert-at-contact" else None)


def test_the_committed_results_load_and_name_registered_methods() -> None:
    files = sorted((RESULTS / "study").rglob("eval*.json"))
    assert files
    for path in files:
        for entry in load_results([path]):
            name = entry["method"]
            assert name in set(MethodName) or name.startswith(f"{MethodName.CORRECTIONS}-"), path
    assert {json.loads(p.read_text())[0]["method"] for p in files} >= set(DEFAULT_METHODS)
