"""Slow-fast policy, the embedded backbone, closed-loop evaluation and the report."""

import json
import math

import numpy as np
import pytest

from adapter.force_update import ForceUpdate
from adapter.train import TrainConfig, train_adapter
from core.errors import ConfigError, InputFileError, OutputExistsError
from dataset.backbones.hold import HoldBackbone
from dataset.backbones.registry import make_backbone
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from recorder.reader import read_episode
from study.analysis.report import render_report, write_report
from study.evaluation.eval_result import write_results
from study.evaluation.evaluate import evaluate
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.names import MethodName
from study.training.train_backbone import BackboneTrainConfig, train_backbone
from tests.adapter.test_train import SMALL
from vtb.cli import main


@pytest.fixture(scope="module")
def adapter_run(exported, tmp_path_factory):
    res = tmp_path_factory.mktemp("res") / "hold"
    build_residuals(
        exported,
        HoldBackbone(),
        res,
        ResidualConfig(stride=3),
        progress=False,
        log=lambda line: None,
    )
    run = tmp_path_factory.mktemp("run") / "adapter"
    cfg = TrainConfig(
        steps=3, chunks_per_batch=4, steps_per_chunk=4, eval_every=3, checkpoint_every=3
    )
    train_adapter(res, run, cfg, SMALL, progress=False)
    return run


def test_eval_records_trials_and_encodes_each_chunk_once(adapter_run, tmp_path) -> None:
    calls = []
    result = evaluate(
        MethodRun(MethodName.VT_BRIDGE, HoldBackbone(50), adapter_run),
        EvalSettings("pump_bottle", trials=2, seed=900, out=tmp_path / "trials", max_duration=2.0),
        on_trial=lambda outcome, policy: calls.append(policy),
    )
    assert result.trials == 2 and [o.seed for o in result.outcomes] == [900, 901]
    for outcome, policy in zip(result.outcomes, calls, strict=True):
        ep = read_episode(outcome.file, images=False)
        assert ep.complete and ep.header.source == "vt-bridge" and ep.leader_q is None
        ticks = math.ceil(outcome.duration * 30 - 1e-9)
        assert policy.backbone_calls == math.ceil(ticks / 50)
        assert policy.encodes == policy.backbone_calls  # one encoding per chunk
        # Each trial records its chunks' mean cost, the backbone's and the adapter's added.
        assert outcome.chunk_seconds == policy.backbone_seconds / policy.backbone_calls
        assert outcome.added_seconds == policy.added_seconds / policy.backbone_calls
        assert outcome.chunk_seconds >= 0 and outcome.added_seconds > 0
    path = tmp_path / "eval.json"
    write_results([result], path)
    entry = json.loads(path.read_text())[0]
    assert entry["task"] == "pump_bottle" and entry["trials"] == 2
    assert {"n_strict", "n_loose", "sr_strict", "rho_sl", "outcomes"} <= set(entry)
    assert entry["outcomes"][0]["seed"] == 900 and entry["outcomes"][0]["chunk_seconds"] >= 0
    with pytest.raises(OutputExistsError):
        evaluate(
            MethodRun(MethodName.VT_BRIDGE, HoldBackbone(50), adapter_run),
            EvalSettings("pump_bottle", 1, 900, tmp_path / "trials"),
        )


def test_backbone_alone_holds_still(tmp_path) -> None:
    result = evaluate(
        MethodRun(MethodName.BACKBONE, HoldBackbone()),
        EvalSettings("flip_rocker_switch", trials=1, seed=901, out=tmp_path, max_duration=1.0),
    )
    ep = read_episode(result.outcomes[0].file, images=False)
    assert result.method == "backbone" and not result.n_loose
    assert np.abs(ep.q_des - ep.q_des[0]).max() < 1e-3


def test_a_prefetched_vt_bridge_trial_is_the_same_twice(adapter_run, tmp_path) -> None:
    """With ``--prefetch`` the chunks come from a thread; the seed still fixes the trial."""

    def run(out: str):
        settings = EvalSettings(
            "pump_bottle", 1, 920, tmp_path / out, max_duration=2.0, prefetch_ticks=20
        )
        return evaluate(MethodRun(MethodName.VT_BRIDGE, HoldBackbone(50), adapter_run), settings)

    a, b = (read_episode(r.outcomes[0].file, images=False) for r in (run("a"), run("b")))
    np.testing.assert_array_equal(a.q_des, b.q_des)
    assert len(a.q_des) == len(b.q_des) > 50  # past the first chunk's end


def test_eval_resumes_past_recorded_trials_but_not_partial_ones(tmp_path) -> None:
    def run(trials: int, resume: bool):
        settings = EvalSettings(
            "flip_rocker_switch", trials, seed=910, out=tmp_path, max_duration=0.5, resume=resume
        )
        return evaluate(MethodRun(MethodName.BACKBONE, HoldBackbone()), settings)

    first = run(1, resume=False)
    again = run(2, resume=True)
    assert again.outcomes[0] == first.outcomes[0] and [o.seed for o in again.outcomes] == [910, 911]
    with pytest.raises(OutputExistsError):
        run(2, resume=False)
    partial = tmp_path / "flip_rocker_switch_000912_backbone.mcap.partial"
    partial.write_bytes(b"")
    with pytest.raises(OutputExistsError, match="partial"):
        run(3, resume=True)


def test_report_renders_both_tables(tmp_path) -> None:
    entries = [
        {"task": "pump_bottle", "method": "backbone", "trials": 20, "n_strict": 1, "n_loose": 15},
        {"task": "pump_bottle", "method": "vt-bridge", "trials": 20, "n_strict": 14, "n_loose": 16},
        {"task": "insert_plug", "method": "vt-bridge", "trials": 20, "n_strict": 0, "n_loose": 0},
    ]
    text = render_report(entries)
    assert "Strict success rate" in text and "Conditional completion" in text
    assert "| vt-bridge | 70.0 (14/20, 48.1-85.5) | 0.0 (0/20, 0.0-16.1) | 35.0 |" in text
    assert "| backbone | 6.7 (1/15, 1.2-29.8) | - | 6.7 |" in text  # rho of 1/15; no plug entry
    src = tmp_path / "r.json"
    src.write_text(json.dumps(entries))
    (out,) = write_report([src], tmp_path / "tables.md")
    assert out.read_text() == text
    bad = tmp_path / "bad.json"
    bad.write_text('{"task": "pump_bottle"}')
    with pytest.raises(InputFileError, match="entries need"):
        write_report([bad], tmp_path / "t2.md")
    assert main(["report", str(src), "--out", str(tmp_path / "t3.md")]) == 0


def test_train_backbone_gives_a_lerobot_checkpoint(exported, tmp_path) -> None:
    out = tmp_path / "ckpt"
    summary = train_backbone(
        exported,
        out,
        BackboneTrainConfig(steps=3, dim_model=32, heads=2, feedforward=64),
        progress=False,
    )
    assert summary["inputs"] == ["observation.state", "observation.environment_state"]
    assert summary["parameters"] > 0 and summary["train_seconds"] > 0
    backbone = make_backbone(f"lerobot:{out}")
    assert backbone.horizon == 50
    assert not any("wrench" in k or "effort" in k or "images" in k for k in backbone.input_keys)
    chunk = backbone.predict_chunk(
        {"observation.state": np.zeros(8), "observation.environment_state": np.array([0.5, 0.0])}
    )
    assert chunk.shape == (50, 8)


def test_refiner_trains_refines_and_runs_in_eval(adapter_run, tmp_path) -> None:
    import torch

    from study.training.refiner import ChunkRefiner, RefinerConfig
    from study.training.train_refiner import RefinerTrainConfig, load_refiner, train_refiner

    res = json.loads((adapter_run / "config.json").read_text())["residuals"]
    cfg = RefinerConfig(channels=16, cond_dim=16)
    torch.manual_seed(0)
    untrained = ChunkRefiner(cfg)
    a0 = torch.randn(2, 50, 8)
    assert torch.equal(untrained.refine(a0, torch.zeros(2, 7)), a0)  # zero-init: identity
    short = train_refiner(res, tmp_path / "r1", RefinerTrainConfig(steps=2), cfg, progress=False)
    lines: list[str] = []
    longer = train_refiner(
        res, tmp_path / "r2", RefinerTrainConfig(steps=120), cfg, progress=False, log=lines.append
    )
    assert longer["train_loss"] < short["train_loss"]
    assert any("step 120 of 120, loss" in line for line in lines), "a log line stands for the bar"
    refiner = load_refiner(tmp_path / "r2")
    refined = refiner.refine(a0, torch.zeros(2, 7))
    assert refined.shape == a0.shape and not torch.equal(refined, a0)
    args = ["eval", "--task", "pump_bottle", "--backbone", "hold:50", "--refiner"]
    args += [str(tmp_path / "r2"), "--trials", "2", "--seed", "950", "--workers", "2"]
    args += ["--out", str(tmp_path / "trials"), "--json", str(tmp_path / "r.json")]
    assert main([*args, "--limit", "1.0"]) == 0
    entry = json.loads((tmp_path / "r.json").read_text())[0]
    assert entry["method"] == MethodName.REFINER == "vla-touch-refiner"
    assert [o["seed"] for o in entry["outcomes"]] == [950, 951]
    for outcome in entry["outcomes"]:
        assert outcome["file"].startswith("trials/")  # relative to the JSON's folder
        ep = read_episode(tmp_path / outcome["file"], images=False)
        assert ep.complete and ep.header.source == MethodName.REFINER and ep.time[-1] <= 1.0


def test_cartesian_adapter_drives_the_follower_through_ik(exported, tmp_path) -> None:
    from dataset.residuals.choices import Space

    res = tmp_path / "cart"
    build_residuals(
        exported,
        HoldBackbone(),
        res,
        ResidualConfig(space=Space.CARTESIAN, stride=5),
        progress=False,
        log=lambda line: None,
    )
    run = tmp_path / "run"
    cfg = TrainConfig(
        steps=2, chunks_per_batch=4, steps_per_chunk=4, eval_every=2, checkpoint_every=2
    )
    train_adapter(res, run, cfg, SMALL, progress=False)
    result = evaluate(
        MethodRun(MethodName.VT_BRIDGE, HoldBackbone(50), run),
        EvalSettings("pump_bottle", 1, 960, tmp_path / "trials", max_duration=1.0),
    )
    ep = read_episode(result.outcomes[0].file, images=False)
    assert np.isfinite(ep.q_des).all() and np.abs(ep.q_des - ep.q_des[0]).max() < 0.05


class _Readout:
    """The follower's measured signals, with a force that changes every tick."""

    def __init__(self, tick: int) -> None:
        self.q = np.r_[np.zeros(7), 0.02, 0.02]
        self.qd = np.zeros(9)
        self.tau_ext = np.full(7, float(tick))
        self.wrench_ext = np.full(6, float(tick))
        self.time = tick / 30.0


@pytest.mark.parametrize("update", list(ForceUpdate))
def test_the_force_window_is_held_per_chunk_only_when_asked(adapter_run, update) -> None:
    from adapter.checkpoint import load_adapter
    from adapter.policy import SlowFastPolicy
    from teleop.tasks.registry import TASKS

    adapter = load_adapter(adapter_run)
    seen = []
    residual = adapter.residual

    def spy(z_a, forces, step, action):
        seen.append(forces[0, -1, 0].item())  # the newest reading in the window
        return residual(z_a, forces, step, action)

    adapter.residual = spy
    task = TASKS.create("pump_bottle")
    policy = SlowFastPolicy(
        HoldBackbone(50),
        adapter,
        tool=task.tool,
        visible={"bottle_x": 0.5, "bottle_y": 0.0},
        instruction=task.instruction,
        seed=0,
        force_update=update,
    )
    policy.reset(_Readout(0))
    for tick in range(60):  # two chunks of 50
        policy.step(_Readout(tick), 0.0)
    held = [0.0] * 50 + [50.0] * 10
    assert seen == (held if update is ForceUpdate.CHUNK else [float(t) for t in range(60)])


def test_eval_names_the_held_window_diagnostic(adapter_run, tmp_path) -> None:
    result = evaluate(
        MethodRun(MethodName.CHUNK_FORCE, HoldBackbone(50), adapter_run),
        EvalSettings("pump_bottle", trials=1, seed=905, out=tmp_path / "trials", max_duration=0.3),
    )
    assert result.method == "vt-bridge-chunk-force"
    assert read_episode(result.outcomes[0].file, images=False).header.source == result.method
    with pytest.raises(ConfigError, match="needs --adapter"):
        evaluate(
            MethodRun(MethodName.CHUNK_FORCE, HoldBackbone(50)),
            EvalSettings("pump_bottle", 1, 906, tmp_path / "t2"),
        )
