"""The paper's study in simulation, end to end, at a scale set by flags.

1. record demos per task and export them; 2. train the embedded backbone per task;
3. build residuals (desired and executed targets); 4. train the two adapters and the
VLA-Touch-style refiner; 5. evaluate the backbone alone, VT-Bridge, the executed-target
ablation and the refiner on unseen seeds; 6. write the tables. Every stage writes into one
folder and is skipped when its output exists, so an interrupted study resumes.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from adapter.checkpoint import checkpoint_step
from adapter.train import TrainConfig, train_adapter
from dataset.action_space import Target
from dataset.backbones.registry import make_backbone
from dataset.export import export
from dataset.residual_config import ResidualConfig
from dataset.residuals import build_residuals
from recorder.record import record_many, targets
from recorder.writer import PARTIAL_SUFFIX
from study.evaluate import EvalResult, evaluate
from study.report import render_report
from study.train_backbone import BackboneTrainConfig, train_backbone
from study.train_refiner import RefinerTrainConfig, train_refiner
from teleop.config import TeleopConfig

DEMO_SEED = 1000
EVAL_SEED = 100000
"""Evaluation seeds start far from the demonstration seeds: unseen variations."""


@dataclass(frozen=True)
class StudyConfig:
    tasks: tuple[str, ...] = (
        "pump_bottle",
        "clean_whiteboard",
        "insert_plug",
        "flip_rocker_switch",
    )
    demos: int = 50
    trials: int = 20
    backbone_steps: int = 6000
    adapter_steps: int = 10000
    refiner_steps: int = 3000
    workers: int = 2
    trial_limit: float = 90.0


def run_study(out: Path, cfg: StudyConfig, log=print) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    results: list[EvalResult] = []
    for task in cfg.tasks:
        base = out / task
        demos = base / "demos"
        missing = len(targets(demos, task, DEMO_SEED, cfg.demos, skip_finished=True))
        if missing:
            for partial in sorted(demos.glob(f"*{PARTIAL_SUFFIX}")):
                log(f"[{task}] {partial}: an interrupted recording, discarded and recorded again")
                partial.unlink()
            log(f"[{task}] recording {missing} of {cfg.demos} demos")
            record_many(
                task,
                cfg.demos,
                demos,
                DEMO_SEED,
                cfg.workers,
                TeleopConfig(),
                lambda s: None,
                lambda dt: None,
                skip_finished=True,
            )
        lerobot = base / "lerobot"
        if not lerobot.exists():
            log(f"[{task}] exporting")
            export([demos], lerobot, repo_id=f"local/{task}", log=log, progress=False)
        backbone_dir = base / "backbone"
        if not backbone_dir.exists():
            log(f"[{task}] training the backbone ({cfg.backbone_steps} steps)")
            train_backbone(
                lerobot,
                backbone_dir,
                BackboneTrainConfig(steps=cfg.backbone_steps),
                repo_id=f"local/{task}",
                progress=False,
            )
        backbone = make_backbone(f"lerobot:{backbone_dir}")
        runs = {}
        for target in (Target.DESIRED, Target.EXECUTED):
            res = base / f"residuals_{target.value}"
            if not res.exists():
                log(f"[{task}] residuals ({target.value})")
                build_residuals(
                    lerobot,
                    backbone,
                    res,
                    ResidualConfig(target=target),
                    repo_id=f"local/{task}",
                    progress=False,
                    log=log,
                )
            run = base / f"adapter_{target.value}"
            if checkpoint_step(run) < cfg.adapter_steps:
                log(f"[{task}] training the adapter ({target.value}, {cfg.adapter_steps} steps)")
                train_adapter(
                    res,
                    run,
                    TrainConfig(steps=cfg.adapter_steps),
                    resume=(run / "config.json").exists(),
                    progress=False,
                )
            runs[target] = run
        refiner = base / "refiner"
        if checkpoint_step(refiner) < cfg.refiner_steps:
            log(f"[{task}] training the refiner ({cfg.refiner_steps} steps)")
            shutil.rmtree(refiner, ignore_errors=True)  # it does not resume: start again
            train_refiner(
                base / "residuals_desired",
                refiner,
                RefinerTrainConfig(steps=cfg.refiner_steps),
                progress=False,
            )
        methods = (
            ("backbone", None, None),
            ("vt-bridge", runs[Target.DESIRED], None),
            ("vt-bridge-executed", runs[Target.EXECUTED], None),
            ("vla-touch-refiner", None, refiner),
        )
        for method, run, refiner_run in methods:
            path = base / f"eval_{method}.json"
            if path.exists():
                results.append(_load(path, task, method))
                continue
            for partial in sorted((base / "trials").glob(f"*_{method}.mcap{PARTIAL_SUFFIX}")):
                log(f"[{task}] {partial}: an interrupted trial, discarded and run again")
                partial.unlink()
            log(f"[{task}] evaluating {method} ({cfg.trials} trials)")
            result = evaluate(
                task,
                backbone,
                run,
                cfg.trials,
                EVAL_SEED,
                base / "trials",
                method=method,
                max_duration=cfg.trial_limit,
                refiner_run=refiner_run,
                workers=cfg.workers,
                resume=True,
            )
            path.write_text(json.dumps([result.to_dict()], indent=1))
            results.append(result)
            log(
                f"[{task}] {method}: strict {result.n_strict}/{result.trials}, "
                f"loose {result.n_loose}/{result.trials}"
            )
    tables = out / "tables.md"
    tables.write_text(render_report([r.to_dict() for r in results]))
    return tables


def _load(path: Path, task: str, method: str) -> EvalResult:
    data = json.loads(path.read_text())[0]
    result = EvalResult(task, method, data["trials"], data["n_strict"], data["n_loose"])
    return result
