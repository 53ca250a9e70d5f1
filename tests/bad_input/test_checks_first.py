"""Everything that can be checked before the first demonstration or trial is: an unreachable
``--ray-address``, an output folder that cannot be written, a ``--method`` that is no plain
name, a backbone too big for memory, dagger's rollout seeds on the evaluation's. Each refusal
is one line naming the flag or the value and leaves no output folder, ``round_1/`` or
``.partial`` behind."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from tests.bad_input.refusal import Case, assert_refused, can_unshare


def _closed_port() -> int:
    """A local port nothing listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _eval(fx, *extra: str) -> list[str]:
    return [
        *("eval", "--task", "pump_bottle", "--backbone", "hold:50", "--trials", "1"),
        *("--limit", "0.2", "--out", str(fx.tmp / "trials"), "--json", str(fx.tmp / "e.json")),
        *extra,
    ]


def _dagger(fx, *extra: str, episodes: str = "1") -> list[str]:
    return [
        *("dagger", "--backbone", "hold:50", "--adapter", str(fx.run), "--episodes", episodes),
        *("--limit", "0.3", "--camera-size", "32x24", "--out", str(fx.tmp / "loop"), *extra),
    ]


def _record_policy(fx, *extra: str) -> list[str]:
    return [
        *("record-policy", "--policy", "hold:50", "--limit", "0.3", "--camera-size", "32x24"),
        *("--out", str(fx.tmp / "rp"), *extra),
    ]


HUGE = "hold:99999999999"
"""A backbone whose chunk alone is 5.8 TiB."""

CASES = [
    Case(
        "eval-ray-unreachable",
        lambda fx: _eval(fx, "--executor", "ray", "--ray-address", f"127.0.0.1:{fx.port}"),
        lambda fx: "--ray-address",
    ),
    Case(
        "record-ray-unreachable",
        lambda fx: [
            *("record", "--episodes", "1", "--out", str(fx.tmp / "rec")),
            *("--executor", "ray", "--ray-address", f"127.0.0.1:{fx.port}"),
        ],
        lambda fx: "--ray-address",
    ),
    *(
        Case(f"method-{i}", lambda fx, m=m: _eval(fx, f"--method={m}"), lambda fx: "--method")
        for i, m in enumerate(("a/b", "../up", "two words", "-dash", "tab\tin", "semi;colon"))
    ),
    Case("eval-huge-backbone", lambda fx: [*_eval(fx)[:4], HUGE, *_eval(fx)[5:]], lambda fx: HUGE),
    Case(
        "record-policy-huge",
        lambda fx: [*_record_policy(fx)[:2], HUGE, *_record_policy(fx)[3:]],
        lambda fx: HUGE,
    ),
    Case(
        "residuals-huge",
        lambda fx: ["residuals", str(fx.exported), "--backbone", HUGE, "--out", str(fx.tmp / "r")],
        lambda fx: HUGE,
    ),
    Case("dagger-huge", lambda fx: [*_dagger(fx)[:2], HUGE, *_dagger(fx)[3:]], lambda fx: HUGE),
    *(
        Case(f"dagger-seed-{s}", lambda fx, s=s: _dagger(fx, "--seed", s), lambda fx: "--seed")
        for s in ("100000", "150000", "200000", "250000")
    ),
    Case(
        "dagger-last-seed-on-evaluation",
        lambda fx: _dagger(fx, "--seed", "99999", episodes="2"),
        lambda fx: "--seed 99999",
    ),
    Case(
        "dagger-seeds-run-into-evaluation",
        lambda fx: _dagger(fx, "--seed", "99990", "--rounds", "3", episodes="5"),
        lambda fx: "--seed 99990",
    ),
    Case("dagger-limit-0", lambda fx: _dagger(fx, "--limit", "0"), lambda fx: "--limit"),
    Case("dagger-keep-corrections", lambda fx: _dagger(fx, "--keep", "k"), lambda fx: "--keep"),
    Case(
        "dagger-keep-a-file",
        lambda fx: [
            *("dagger", "--labeller", "operator", "--from", str(fx.tmp / "start")),
            *("--keep", str(fx.run / "config.json"), "--out", str(fx.tmp / "loop")),
        ],
        lambda fx: "--keep",
    ),
    # fx.run's residuals name their forces otherwise than an export does
    Case("dagger-force-names", lambda fx: _dagger(fx), lambda fx: "force_names"),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_checked_before_any_work(case: Case, fx, exported, tmp_path, capsys) -> None:
    fx.tmp, fx.port, fx.exported = tmp_path, _closed_port(), exported
    line = assert_refused(capsys, case.argv(fx), case.names(fx), [fx.run, exported], [])
    assert not any(tmp_path.iterdir()), "an output (folder, round_1/, .partial) was left"
    if "huge" in case.id:
        assert "bytes" in line and "TiB" in line


def _output_flags(fx, ro: Path, ok: Path) -> dict[str, tuple[list[str], str]]:
    """Each command's output flag pointed at the read-only folder ``ro`` (a new path in it, or
    ``ro`` itself where an existing folder is taken), the other outputs at ``ok``: id -> (argv,
    the flag its refusal names)."""
    rec, root, res, run = str(fx.recording), str(fx.exported), str(fx.res), str(fx.run)
    eval_args = ["eval", "--task", "pump_bottle", "--backbone", "hold:50", "--limit", "0.2"]
    rp = ["record-policy", "--policy", "hold:50", "--limit", "0.3", "--camera-size", "32x24"]
    dagger = ["dagger", "--backbone", "hold:50", "--adapter", run, "--episodes", "1"]
    export = ["export", rec, "--include-incomplete", "--quiet"]
    cases = {
        "demo": (["demo", "--out", f"{ro}/d"], "--out"),
        "record": (["record", "--out", f"{ro}/r", "--camera-size", "32x24"], "--out"),
        "record-in-ro": (["record", "--out", str(ro), "--camera-size", "32x24"], "--out"),
        "recover": (["recover", rec, "--output", f"{ro}/x.mcap"], "--output"),
        "export": ([*export, "--out", f"{ro}/root"], "--out"),
        "residuals": (["residuals", root, "--backbone", "hold:50", "--out", f"{ro}/r"], "--out"),
        "train-adapter": (["train-adapter", res, "--out", f"{ro}/run"], "--out"),
        "train-backbone": (["train-backbone", root, "--out", f"{ro}/bb"], "--out"),
        "train-privileged": (["train-privileged-adapter", res, "--out", f"{ro}/p"], "--out"),
        "train-refiner": (["train-refiner", res, "--out", f"{ro}/f"], "--out"),
        "eval-json": ([*eval_args, "--out", f"{ok}/t", "--json", f"{ro}/e.json"], "--json"),
        "eval-out": ([*eval_args, "--out", f"{ro}/t", "--json", f"{ok}/e.json"], "--out"),
        "eval-out-ro": ([*eval_args, "--out", str(ro), "--json", f"{ok}/e.json"], "--out"),
        "benchmark": (["benchmark", "--out", f"{ro}/s", "--tasks", "pump_bottle"], "--out"),
        "recipe": (["recipe", "--task", "pump_bottle", "--out", f"{ro}/rc"], "--out"),
        "report": (["report", str(fx.good), "--out", f"{ro}/t.md"], "--out"),
        "diagnose": (["diagnose", rec, "--out", f"{ro}/d.md"], "--out"),
        "view": (["view", rec, "--save", f"{ro}/v.rrd"], "--save"),
        "view-dataset": (["view", "--dataset", root, "--save", f"{ro}/v.rrd"], "--save"),
        "plot": (["plot", rec, "--out", f"{ro}/p.png"], "--out"),
        "record-policy": ([*rp, "--out", f"{ro}/rp"], "--out"),
        "record-policy-in-ro": ([*rp, "--out", str(ro)], "--out"),
        "dagger": ([*dagger, "--out", f"{ro}/loop"], "--out"),
    }
    return cases


@pytest.mark.skipif(not can_unshare(), reason="needs unshare -rm for a read-only mount")
def test_every_output_flag_at_a_read_only_folder_is_refused_first(
    fx, exported, recordings, tmp_path
) -> None:
    ro, ok = tmp_path / "ro", tmp_path / "ok"
    ro.mkdir()
    ok.mkdir()
    fx.recording, fx.exported = recordings / "pump_bottle_000001.mcap", exported
    fx.good = tmp_path / "good.json"
    entry = {"task": "pump_bottle", "method": "backbone", "trials": 1, "n_strict": 0}
    fx.good.write_text(json.dumps([{**entry, "n_loose": 0}]))
    cases = _output_flags(fx, ro, ok)
    spec = tmp_path / "cases.json"
    spec.write_text(json.dumps({k: argv for k, (argv, _) in cases.items()}))
    driver = [sys.executable, "-m", "tests.bad_input.read_only_driver", str(ro), str(spec)]
    done = subprocess.run(["unshare", "-rm", *driver], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    results = {r["case"]: r for r in map(json.loads, done.stdout.splitlines())}
    assert set(results) == set(cases)
    wrong = {}
    for name, (argv, flag) in cases.items():
        lines = results[name]["err"].strip().splitlines()
        good = (
            results[name]["rc"] == 2
            and len(lines) == 1
            and lines[0].startswith(f"vtb {argv[0]}: error: {flag} ")
            and "cannot write" in lines[0]
        )
        if not good:
            wrong[name] = results[name]
    assert not wrong, wrong
    assert not any(ok.iterdir()), "an output was written beside the refused one"
