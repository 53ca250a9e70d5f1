"""Bad input to ``vtb eval``, ``benchmark``, ``report`` and ``diagnose``: each refused before
any trial runs, with one line naming the flag or the file; no output left behind."""

from __future__ import annotations

import json

import pytest

from tests.bad_input.refusal import Case, assert_refused

ENTRY = {"task": "pump_bottle", "method": "backbone", "trials": 2, "n_strict": 1, "n_loose": 1}


@pytest.fixture(scope="module")
def files(fx):
    """An eval JSON, one that exists already, the partial file of an interrupted eval, junk."""
    fx.good = fx.base / "good.json"
    fx.good.write_text(json.dumps([ENTRY]))
    fx.interrupted = fx.base / "interrupted.json"
    partial = fx.base / "interrupted.json.partial"
    partial.write_text(json.dumps([{**ENTRY, "unfinished": {"trials_planned": 5}}]))
    fx.partial = partial
    fx.junk = fx.base / "junk.mcap"
    fx.junk.write_bytes(b"\x89MCAP0\r\n not really")
    return fx


def _eval(fx, *extra: str, out=None, json_path=None) -> list[str]:
    return [
        "eval",
        "--task",
        "pump_bottle",
        "--backbone",
        "hold:50",
        "--trials",
        "1",
        "--limit",
        "0.2",
        "--out",
        str(out or fx.tmp / "trials"),
        "--json",
        str(json_path or fx.tmp / "e.json"),
        *extra,
    ]


EVAL = [
    Case("trials-0", lambda fx: _eval(fx, "--trials", "0"), lambda fx: "--trials"),
    Case("trials-neg", lambda fx: _eval(fx, "--trials", "-1"), lambda fx: "--trials"),
    Case("seed-neg", lambda fx: _eval(fx, "--seed", "-1"), lambda fx: "--seed"),
    Case("workers-0", lambda fx: _eval(fx, "--workers", "0"), lambda fx: "--workers"),
    Case("limit-0", lambda fx: _eval(fx, "--limit", "0"), lambda fx: "--limit"),
    Case("limit-nan", lambda fx: _eval(fx, "--limit", "nan"), lambda fx: "--limit"),
    Case("latency-neg", lambda fx: _eval(fx, "--latency", "-1"), lambda fx: "--latency"),
    Case("prefetch-neg", lambda fx: _eval(fx, "--prefetch", "-1"), lambda fx: "--prefetch"),
    Case(
        "prefetch-past-chunk",
        lambda fx: _eval(fx, "--prefetch", "50"),
        lambda fx: "--prefetch",
        lambda fx: [fx.tmp / "trials"],
    ),
    Case(
        "prefetch-and-latency",
        lambda fx: _eval(fx, "--prefetch", "3", "--latency", "2"),
        lambda fx: "--prefetch",
    ),
    Case(
        "json-parent-file",
        lambda fx: _eval(fx, json_path=fx.afile / "x.json"),
        lambda fx: str(fx.afile),
    ),
    Case("json-exists", lambda fx: _eval(fx, json_path=fx.good), lambda fx: str(fx.good)),
    Case(
        "json-partial-left",
        lambda fx: _eval(fx, json_path=fx.interrupted),
        lambda fx: str(fx.partial),
    ),
    Case("out-is-file", lambda fx: _eval(fx, out=fx.afile), lambda fx: str(fx.afile)),
    Case(
        "unknown-task",
        lambda fx: ["eval", "--task", "nope", *_eval(fx)[3:]],
        lambda fx: "nope",
    ),
    Case(
        "backbone-unknown-kind",
        lambda fx: [*_eval(fx)[:4], "nope:1", *_eval(fx)[5:]],
        lambda fx: "nope",
    ),
    Case(
        "adapter-not-a-run",
        lambda fx: _eval(fx, "--adapter", str(fx.res)),
        lambda fx: str(fx.res),
    ),
    Case(
        "adapter-weights-truncated",
        lambda fx: _eval(fx, "--adapter", str(fx.run_bad_weights)),
        lambda fx: "model.safetensors",
    ),
    Case(
        "adapter-config-damaged",
        lambda fx: _eval(fx, "--adapter", str(fx.run_bad_config)),
        lambda fx: "config.json",
    ),
    Case(
        "adapter-checkpoint-missing",
        lambda fx: _eval(fx, "--adapter", str(fx.run_missing_checkpoint)),
        lambda fx: "latest.json",
    ),
    Case(
        "adapter-unfinished",
        lambda fx: _eval(fx, "--adapter", str(fx.unfinished)),
        lambda fx: "--allow-unfinished",
    ),
    Case("refiner-not", lambda fx: _eval(fx, "--refiner", str(fx.run)), lambda fx: "not a refiner"),
    Case(
        "privileged-not",
        lambda fx: _eval(fx, "--privileged-adapter", str(fx.run)),
        lambda fx: "not a privileged",
    ),
    Case(
        "two-methods",
        lambda fx: _eval(fx, "--adapter", str(fx.run), "--expert-at-contact"),
        lambda fx: "at most one",
    ),
]


def _bench(fx, *extra: str, out=None) -> list[str]:
    return ["benchmark", "--out", str(out or fx.tmp / "study"), "--tasks", "pump_bottle", *extra]


BENCHMARK = [
    Case(f"{flag}-{value}", lambda fx, f=flag, v=value: _bench(fx, f, v), lambda fx, f=flag: f)
    for flag, value in (
        ("--trials", "0"),
        ("--demos", "0"),
        ("--backbone-steps", "0"),
        ("--adapter-steps", "-1"),
        ("--refiner-steps", "0"),
        ("--workers", "0"),
        ("--trial-limit", "0"),
        ("--trial-limit", "nan"),
    )
] + [
    Case("out-is-file", lambda fx: _bench(fx, out=fx.afile), lambda fx: str(fx.afile)),
    Case("unknown-task", lambda fx: [*_bench(fx)[:4], "nope"], lambda fx: "nope"),
    Case("peft-without-init", lambda fx: _bench(fx, "--peft"), lambda fx: "--init"),
    Case(
        "init-not-a-checkpoint",
        lambda fx: _bench(fx, "--init", str(fx.tmp)),
        lambda fx: f"{fx.tmp}: --init",
    ),
]

REPORT = [
    Case(
        "missing",
        lambda fx: ["report", str(fx.tmp / "none.json"), "--out", str(fx.tmp / "t.md")],
        lambda fx: "none.json",
    ),
    Case(
        "not-json",
        lambda fx: ["report", str(fx.afile), "--out", str(fx.tmp / "t.md")],
        lambda fx: str(fx.afile),
    ),
    Case(
        "duplicate",
        lambda fx: ["report", str(fx.good), str(fx.good), "--out", str(fx.tmp / "t.md")],
        lambda fx: "given twice",
    ),
    Case(
        "unfinished-eval",
        lambda fx: ["report", str(fx.partial), "--out", str(fx.tmp / "t.md")],
        lambda fx: "unfinished",
    ),
    Case(
        "out-exists",
        lambda fx: ["report", str(fx.good), "--out", str(fx.good)],
        lambda fx: str(fx.good),
    ),
]

DIAGNOSE = [
    Case("missing", lambda fx: ["diagnose", str(fx.tmp / "x.mcap")], lambda fx: "x.mcap"),
    Case("not-mcap", lambda fx: ["diagnose", str(fx.junk)], lambda fx: str(fx.junk)),
    Case(
        "out-exists",
        lambda fx: ["diagnose", str(fx.junk), "--out", str(fx.good)],
        lambda fx: str(fx.good),
    ),
]

TABLE = [
    pytest.param(c, id=f"{name}-{c.id}")
    for name, cases in (
        ("eval", EVAL),
        ("benchmark", BENCHMARK),
        ("report", REPORT),
        ("diagnose", DIAGNOSE),
    )
    for c in cases
]


@pytest.mark.parametrize("case", TABLE)
def test_study_command_refuses(case: Case, files, tmp_path, capsys) -> None:
    fx = files
    fx.tmp = tmp_path
    inputs = [fx.res, fx.run, fx.unfinished, fx.run_bad_weights, fx.good, fx.partial, fx.junk]
    assert_refused(capsys, case.argv(fx), case.names(fx), inputs, case.absent(fx))
    assert not any(tmp_path.iterdir()), "an output was created"
