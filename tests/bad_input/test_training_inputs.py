"""Bad input to the training commands and ``vtb residuals``: each refused before any work with
one line that names the flag or the file; inputs unchanged; no run folder left behind."""

from __future__ import annotations

import pytest

from tests.bad_input.refusal import Case, assert_refused


def _adapter(fx, *extra: str, res=None, out=None) -> list[str]:
    out = out or fx.tmp / "run"
    return ["train-adapter", str(res or fx.res), "--out", str(out), "--quiet", *extra]


def _out(fx):
    return [fx.tmp / "run"]


ADAPTER = [
    Case("steps-0", lambda fx: _adapter(fx, "--steps", "0"), lambda fx: "--steps", _out),
    Case("steps-neg", lambda fx: _adapter(fx, "--steps", "-1"), lambda fx: "--steps", _out),
    Case("batch-0", lambda fx: _adapter(fx, "--batch-size", "0"), lambda fx: "--batch-size", _out),
    Case(
        "batch-12", lambda fx: _adapter(fx, "--batch-size", "12"), lambda fx: "--batch-size", _out
    ),
    Case("lr-0", lambda fx: _adapter(fx, "--lr", "0"), lambda fx: "--lr", _out),
    Case("lr-nan", lambda fx: _adapter(fx, "--lr", "nan"), lambda fx: "--lr", _out),
    Case("lr-inf", lambda fx: _adapter(fx, "--lr", "inf"), lambda fx: "--lr", _out),
    Case(
        "contact-weight-neg",
        lambda fx: _adapter(fx, "--contact-weight", "-1"),
        lambda fx: "--contact-weight",
        _out,
    ),
    Case("seed-neg", lambda fx: _adapter(fx, "--seed", "-1"), lambda fx: "--seed", _out),
    Case(
        "processes-0", lambda fx: _adapter(fx, "--processes", "0"), lambda fx: "--processes", _out
    ),
    Case(
        "out-parent-file",
        lambda fx: _adapter(fx, out=fx.afile / "run"),
        lambda fx: str(fx.afile),
    ),
    Case("out-exists", lambda fx: _adapter(fx, out=fx.run), lambda fx: str(fx.run)),
    Case(
        "resume-nothing",
        lambda fx: _adapter(fx, "--resume", out=fx.tmp),
        lambda fx: "nothing to resume",
    ),
    Case(
        "residuals-missing",
        lambda fx: _adapter(fx, res=fx.tmp / "none"),
        lambda fx: "manifest.json",
        _out,
    ),
    Case(
        "episode-truncated",
        lambda fx: _adapter(fx, res=fx.res_truncated),
        lambda fx: "000003.npz",
        _out,
    ),
    Case(
        "episode-missing",
        lambda fx: _adapter(fx, res=fx.res_missing_episode),
        lambda fx: "000002.npz",
        _out,
    ),
    Case(
        "manifest-garbage",
        lambda fx: _adapter(fx, res=fx.res_bad_manifest),
        lambda fx: "manifest.json",
        _out,
    ),
    Case(
        "resume-other-set",
        lambda fx: _adapter(fx, "--resume", "--steps", "9", res=fx.other, out=fx.run),
        lambda fx: "another residual set",
    ),
    Case(
        "resume-fewer-steps",
        lambda fx: _adapter(fx, "--resume", "--steps", "2", out=fx.run),
        lambda fx: "--steps 2",
    ),
]


def _other(cmd: str, fx, *extra: str, res=None, out=None) -> list[str]:
    out = out or fx.tmp / "run"
    return [cmd, str(res or fx.res), "--out", str(out), "--quiet", *extra]


OTHERS = []
for cmd in ("train-refiner", "train-privileged-adapter"):
    OTHERS += [
        Case(
            f"{cmd}-steps-0", lambda fx, c=cmd: _other(c, fx, "--steps", "0"), lambda fx: "--steps"
        ),
        Case(
            f"{cmd}-steps-neg",
            lambda fx, c=cmd: _other(c, fx, "--steps", "-2"),
            lambda fx: "--steps",
        ),
        Case(
            f"{cmd}-seed-neg", lambda fx, c=cmd: _other(c, fx, "--seed", "-1"), lambda fx: "--seed"
        ),
        Case(
            f"{cmd}-episode-truncated",
            lambda fx, c=cmd: _other(c, fx, "--steps", "2", res=fx.res_truncated),
            lambda fx: "000003.npz",
        ),
        Case(
            f"{cmd}-resume-other-set",
            lambda fx, c=cmd: _other(c, fx, "--resume", "--steps", "9", res=fx.other, out=fx.run),
            lambda fx, c=cmd: (
                "not a privileged" if c == "train-privileged-adapter" else "not a refiner"
            ),
        ),
    ]
OTHERS += [
    Case(
        "privileged-hidden-missing",
        lambda fx: _other("train-privileged-adapter", fx, "--hidden", str(fx.tmp / "h.json")),
        lambda fx: "h.json",
    ),
]


def _backbone(fx, *extra: str, out=None) -> list[str]:
    out = out or fx.tmp / "backbone"
    return ["train-backbone", str(fx.res), "--out", str(out), "--quiet", *extra]


BACKBONE = [
    Case("steps-0", lambda fx: _backbone(fx, "--steps", "0"), lambda fx: "--steps"),
    Case("batch-0", lambda fx: _backbone(fx, "--batch-size", "0"), lambda fx: "--batch-size"),
    Case("seed-neg", lambda fx: _backbone(fx, "--seed", "-3"), lambda fx: "--seed"),
    Case("not-a-dataset", lambda fx: _backbone(fx, "--steps", "1"), lambda fx: str(fx.res)),
    Case("resume-nothing", lambda fx: _backbone(fx, "--resume", out=fx.run), lambda fx: "resume"),
    Case("peft-without-init", lambda fx: _backbone(fx, "--peft"), lambda fx: "--init"),
    Case("processes-0", lambda fx: _backbone(fx, "--processes", "0"), lambda fx: "--processes"),
    Case(
        "init-not-a-checkpoint",
        lambda fx: _backbone(fx, "--init", str(fx.run)),
        lambda fx: f"{fx.run}/config.json: --init",
    ),
    Case(
        "lora-rank-0",
        lambda fx: _backbone(fx, "--init", str(fx.run), "--peft", "--lora-rank", "0"),
        lambda fx: "--lora-rank",
    ),
]


def _pretrain(fx, *extra: str, roots=None) -> list[str]:
    roots = roots or [str(fx.res)]
    return ["pretrain-backbone", *roots, "--out", str(fx.tmp / "pre"), "--quiet", *extra]


PRETRAIN = [
    Case("policy-act", lambda fx: _pretrain(fx, "--policy", "act"), lambda fx: "smolvla"),
    Case("not-a-dataset", _pretrain, lambda fx: str(fx.res)),
    Case("steps-0", lambda fx: _pretrain(fx, "--steps", "0"), lambda fx: "--steps"),
]


def _residuals(fx, *extra: str, out=None) -> list[str]:
    out = out or fx.tmp / "res"
    return ["residuals", str(fx.res), "--backbone", "hold:50", "--out", str(out), *extra]


RESIDUALS = [
    Case("window-0", lambda fx: _residuals(fx, "--window", "0"), lambda fx: "--window"),
    Case("horizon-0", lambda fx: _residuals(fx, "--horizon", "0"), lambda fx: "--horizon"),
    Case("stride-neg", lambda fx: _residuals(fx, "--stride", "-1"), lambda fx: "--stride"),
    Case("latency-neg", lambda fx: _residuals(fx, "--latency", "-1"), lambda fx: "--latency"),
    Case("out-exists", lambda fx: _residuals(fx, out=fx.run), lambda fx: str(fx.run)),
    Case("not-a-dataset", _residuals, lambda fx: str(fx.res)),
    Case(
        "backbone-unknown",
        lambda fx: ["residuals", str(fx.res), "--backbone", "nope:1", "--out", str(fx.tmp / "r")],
        lambda fx: "nope",
    ),
]

TABLE = (
    [pytest.param(c, id=f"train-adapter-{c.id}") for c in ADAPTER]
    + [pytest.param(c, id=c.id) for c in OTHERS]
    + [pytest.param(c, id=f"train-backbone-{c.id}") for c in BACKBONE]
    + [pytest.param(c, id=f"pretrain-backbone-{c.id}") for c in PRETRAIN]
    + [pytest.param(c, id=f"residuals-{c.id}") for c in RESIDUALS]
)


@pytest.mark.parametrize("case", TABLE)
def test_training_command_refuses(case: Case, fx, tmp_path, capsys) -> None:
    fx.tmp = tmp_path
    inputs = [fx.res, fx.other, fx.run, fx.res_truncated, fx.afile]
    assert_refused(capsys, case.argv(fx), case.names(fx), inputs, case.absent(fx))
    assert not any(tmp_path.iterdir()), "an output was created"
