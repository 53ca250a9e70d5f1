"""The paper's study in simulation, end to end, at a scale set by flags.

1. record demos per task and export them; 2. train the embedded backbone per task;
3. build residuals (desired and executed targets); 4. train the two adapters, the
VLA-Touch-style refiner, the PRIVILEGED residual adapter (given each episode's hidden
parameters) and the force backbone (wrench and external torques in its state); 5. evaluate the
backbone alone, VT-Bridge, the executed-target ablation, the refiner and the three methods
of the bounds (privileged-residual, expert-at-contact, force-backbone) on unseen seeds;
6. write the tables. Every stage writes into one folder and is skipped when its output exists
(adapters resume from their latest checkpoint), so an interrupted study resumes. Only the
stages the chosen ``methods`` need are run.
"""

from __future__ import annotations

import json
from pathlib import Path

from adapter.train import TrainConfig, train_adapter
from core.executors.base import Executor
from core.partial import PARTIAL_SUFFIX
from core.run.atomic_file import write_json_atomic, write_text_atomic
from core.run.run_folder import checkpoint_step
from dataset.backbones.registry import make_backbone
from dataset.export import export
from dataset.residuals.build import build_residuals
from dataset.residuals.choices import Target
from dataset.residuals.config import ResidualConfig
from recorder.record import record_many, targets
from study.dagger import DaggerConfig, run_dagger
from study.eval_result import trial_path
from study.evaluate import EvalResult, TrialOutcome, evaluate
from study.report import render_report
from study.study_config import (
    CORRECTIONS,
    DEMO_SEED,
    EVAL_SEED,
    METHODS,
    StudyConfig,
    correction_method,
)
from study.study_config import DEFAULT_METHODS as DEFAULT_METHODS  # re-exported
from study.train_backbone import BackboneTrainConfig, read_summary, train_backbone
from study.train_privileged import train_privileged_adapter
from study.train_refiner import RefinerTrainConfig, train_refiner
from teleop.config import TeleopConfig


def run_study(out: Path, cfg: StudyConfig, log=print, executor: Executor | None = None) -> Path:
    """Run the study into ``out``. ``executor`` (default: local processes, ``cfg.workers``)
    runs the recordings and the trials; on a Ray cluster with a GPU the adapters train there
    (the other trainers are CPU-only and run here)."""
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
                executor=executor,
            )
        lerobot = base / "lerobot"
        if not lerobot.exists():
            log(f"[{task}] exporting")
            export([demos], lerobot, repo_id=f"local/{task}", log=log, progress=False)
        backbone_dir = base / "backbone"
        if _backbone_steps(backbone_dir) < cfg.backbone_steps:
            log(f"[{task}] training the backbone ({cfg.backbone_steps} steps)")
            train_backbone(
                lerobot,
                backbone_dir,
                BackboneTrainConfig(steps=cfg.backbone_steps),
                repo_id=f"local/{task}",
                progress=False,
                resume=backbone_dir.exists(),
                log=log,
            )
        backbone = make_backbone(f"lerobot:{backbone_dir}")
        chosen = set(cfg.methods)
        adapter_of = {Target.DESIRED: "vt-bridge", Target.EXECUTED: "vt-bridge-executed"}
        residual_users = {
            Target.DESIRED: {"vt-bridge", "vla-touch-refiner", "privileged-residual", CORRECTIONS},
            Target.EXECUTED: {"vt-bridge-executed"},
        }
        runs = {}
        for target in (Target.DESIRED, Target.EXECUTED):
            res = base / f"residuals_{target.value}"
            if not residual_users[target] & chosen:
                continue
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
            wanted = adapter_of[target] in chosen or (
                target is Target.DESIRED and CORRECTIONS in chosen  # the loop starts from it
            )
            if wanted and checkpoint_step(run) < cfg.adapter_steps:
                log(f"[{task}] training the adapter ({target.value}, {cfg.adapter_steps} steps)")
                if executor is not None and executor.has_gpus():  # a GPU node of the cluster
                    executor.run(_train_adapter_stage, res, run, cfg.adapter_steps, "cuda", gpus=1)
                else:
                    _train_adapter_stage(res, run, cfg.adapter_steps, "cpu", log)
            runs[target] = run
        refiner = base / "refiner"
        if "vla-touch-refiner" in chosen and checkpoint_step(refiner) < cfg.refiner_steps:
            log(f"[{task}] training the refiner ({cfg.refiner_steps} steps)")
            train_refiner(
                base / "residuals_desired",
                refiner,
                RefinerTrainConfig(steps=cfg.refiner_steps),
                resume=(refiner / "config.json").exists(),
                progress=False,
                log=log,
            )
        privileged = base / "adapter_privileged"
        if "privileged-residual" in chosen and checkpoint_step(privileged) < cfg.adapter_steps:
            log(f"[{task}] training the PRIVILEGED adapter ({cfg.adapter_steps} steps)")
            train_privileged_adapter(
                base / "residuals_desired",
                privileged,
                TrainConfig(steps=cfg.adapter_steps),
                resume=(privileged / "config.json").exists(),
                progress=False,
            )
        force_dir = base / "backbone_force"
        if "force-backbone" in chosen and _backbone_steps(force_dir) < cfg.backbone_steps:
            log(f"[{task}] training the force backbone ({cfg.backbone_steps} steps)")
            train_backbone(
                lerobot,
                force_dir,
                BackboneTrainConfig(steps=cfg.backbone_steps, with_force=True),
                repo_id=f"local/{task}",
                progress=False,
                resume=force_dir.exists(),
                log=log,
            )
        if CORRECTIONS in chosen:
            log(f"[{task}] correction loop ({cfg.correction_rounds} rounds)")
            loop = DaggerConfig(
                task,
                runs[Target.DESIRED],
                cfg.correction_rounds,
                cfg.correction_episodes,
                max_duration=cfg.trial_limit,
                train=TrainConfig(steps=cfg.adapter_steps),
            )
            state = run_dagger(loop, backbone, base / "dagger", log=log)
        plans = {
            "backbone": {},
            "vt-bridge": {"adapter_run": runs.get(Target.DESIRED)},
            "vt-bridge-executed": {"adapter_run": runs.get(Target.EXECUTED)},
            "vla-touch-refiner": {"refiner_run": refiner},
            "privileged-residual": {"privileged_run": privileged},
            "expert-at-contact": {"expert_at_contact": True},
            "force-backbone": {},
        }
        evaluations = [(m, plans[m]) for m in METHODS if m in chosen and m != CORRECTIONS]
        if CORRECTIONS in chosen:  # every round's adapter, each its own entry
            evaluations += [
                (correction_method(row["round"]), {"adapter_run": Path(row["adapter"])})
                for row in sorted(state["rounds"], key=lambda row: row["round"])
                if row["round"] <= cfg.correction_rounds
            ]
        for method, plan in evaluations:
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
                make_backbone(f"lerobot:{force_dir}") if method == "force-backbone" else backbone,
                trials=cfg.trials,
                seed=EVAL_SEED,
                out=base / "trials",
                method=method,
                max_duration=cfg.trial_limit,
                workers=cfg.workers,
                resume=True,
                executor=executor,
                **{"adapter_run": None, **plan},
            )
            write_json_atomic(path, [result.to_dict(path.parent)])
            results.append(result)
            log(
                f"[{task}] {method}: strict {result.n_strict}/{result.trials}, "
                f"loose {result.n_loose}/{result.trials}"
            )
    tables = out / "tables.md"
    write_text_atomic(tables, render_report([r.to_dict() for r in results]))
    return tables


def _train_adapter_stage(res: Path, run: Path, steps: int, device: str, log=print) -> None:
    """Train (or continue: a retried Ray task resumes from the latest checkpoint) an adapter."""
    resume = (run / "config.json").exists()
    cfg = TrainConfig(steps=steps, device=device)
    train_adapter(res, run, cfg, resume=resume, progress=False, log=log)


def _backbone_steps(folder: Path) -> float:
    """Steps a backbone checkpoint was trained (0 when missing; inf when it keeps no count, as
    a checkpoint trained before the count existed, taken as finished)."""
    if not folder.exists():
        return 0
    summary = read_summary(folder)
    if summary is None or "finished" not in summary:
        return float("inf")
    return int(summary["steps"])


def _load(path: Path, task: str, method: str) -> EvalResult:
    data = json.loads(path.read_text())[0]
    result = EvalResult(task, method, data["trials"], data["n_strict"], data["n_loose"])
    # The per-trial outcomes too: the report pairs methods seed by seed.
    result.outcomes = [
        TrialOutcome(**{**o, "file": str(trial_path(path, o["file"]))})
        for o in data.get("outcomes", [])
    ]
    return result
