"""The paper's study in simulation, end to end, at a scale set by flags.

Per task, in stages: record the demos and export them; train the embedded backbone; build the
residuals (desired and executed targets) the chosen methods train on; train each chosen
method's run (the registry says which and how: the two adapters, the VLA-Touch-style refiner,
the PRIVILEGED residual adapter, the force backbone); run the correction loop when asked;
evaluate each method on unseen seeds. Then write the tables. Every stage writes into one
folder and is skipped when its output exists (trainings resume from their latest checkpoint),
so an interrupted study resumes. Only the stages the chosen ``methods`` need are run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from adapter.train_config import TrainConfig
from core.executors.base import Executor
from core.partial import PARTIAL_SUFFIX
from core.run.atomic_file import write_json_atomic, write_text_atomic
from dataset.backbone import Backbone
from dataset.backbones.registry import make_backbone
from dataset.export import export
from dataset.residuals.build import build_residuals
from dataset.residuals.choices import Target
from dataset.residuals.config import ResidualConfig
from recorder.record import record_many, targets
from study.analysis.report import render_report
from study.corrections.dagger import DaggerConfig, run_dagger
from study.evaluation.eval_result import EvalResult, read_result, with_timings_of
from study.evaluation.evaluate import evaluate
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.backbone import train_backbone_run
from study.methods.entry import BACKBONE_FOLDER, Method, StudyRun, TrainJob
from study.methods.names import MethodName, correction_method
from study.methods.registry import METHODS
from study.seeds import EVAL_SEED
from study.study_config import StudyConfig
from teleop.config import TeleopConfig


@dataclass(frozen=True)
class TaskStudy:
    """One task's part of the study: its folder, the settings and the chosen methods."""

    task: str
    base: Path
    cfg: StudyConfig
    log: Callable[[str], None]
    executor: Executor | None

    @property
    def lerobot(self) -> Path:
        return self.base / "lerobot"

    @property
    def chosen(self) -> list[Method]:
        """The chosen methods in the registry's order."""
        return [m for m in METHODS if m.in_study and m.name in self.cfg.methods]

    def job(self, run: Path, target: Target | None = None) -> TrainJob:
        residuals = None if target is None else self.base / f"residuals_{target.value}"
        c = self.cfg
        steps = (c.backbone_steps, c.adapter_steps, c.refiner_steps)
        return TrainJob(
            self.task,
            self.lerobot,
            run,
            residuals,
            target,
            *steps,
            self.executor,
            self.log,
            policy=c.policy,
            init=c.init,
            peft=c.peft,
        )


def record_and_export(study: TaskStudy) -> None:
    """The demos (an interrupted recording is recorded again) and their LeRobot export."""
    task, cfg, log = study.task, study.cfg, study.log
    demos = study.base / "demos"
    missing = len(targets(demos, task, cfg.demo_seed, cfg.demos, skip_finished=True))
    if missing:
        for partial in sorted(demos.glob(f"*{PARTIAL_SUFFIX}")):
            log(f"[{task}] {partial}: an interrupted recording, discarded and recorded again")
            partial.unlink()
        log(f"[{task}] recording {missing} of {cfg.demos} demos")
        record_many(
            task,
            cfg.demos,
            demos,
            cfg.demo_seed,
            cfg.workers,
            TeleopConfig(),
            lambda s: None,
            lambda dt: None,
            skip_finished=True,
            executor=study.executor,
        )
    if not study.lerobot.exists():
        log(f"[{task}] exporting")
        export(
            [demos],
            study.lerobot,
            repo_id=f"local/{task}",
            log=log,
            progress=False,
            workers=cfg.workers,
        )


def train_the_backbone(study: TaskStudy) -> Backbone:
    """The embedded backbone, trained (or continued) to ``backbone_steps``."""
    folder = study.base / BACKBONE_FOLDER
    train_backbone_run(study.job(folder))
    return make_backbone(f"lerobot:{folder}")


def _study_runs(study: TaskStudy) -> list[StudyRun]:
    """The runs the chosen methods need, each once."""
    runs = {m.study_run.folder: m.study_run for m in study.chosen if m.study_run is not None}
    return list(runs.values())


def build_the_residuals(study: TaskStudy, backbone: Backbone) -> None:
    """The residual sets (per target) the chosen methods' runs train on."""
    needed = {run.residuals for run in _study_runs(study)}
    for target in (t for t in Target if t in needed):
        res = study.base / f"residuals_{target.value}"
        if not res.exists():
            study.log(f"[{study.task}] residuals ({target.value})")
            build_residuals(
                study.lerobot,
                backbone,
                res,
                ResidualConfig(target=target),
                repo_id=f"local/{study.task}",
                progress=False,
                log=study.log,
            )


def train_the_methods(study: TaskStudy) -> None:
    """Each chosen method's run, trained as its entry says, side by side where the cores
    and ``--workers`` allow (``study.methods.side_by_side``: the runs read the residuals
    and the backbone only, never each other)."""
    from study.methods.side_by_side import slots, train_side_by_side

    jobs = [
        (run.train, study.job(study.base / run.folder, run.residuals)) for run in _study_runs(study)
    ]
    train_side_by_side(jobs, min(slots(len(jobs)), study.cfg.workers))


def correction_loop(study: TaskStudy, backbone: Backbone) -> list[tuple[str, Path]]:
    """The correction loop from the vt-bridge adapter when asked: (name, adapter) per round."""
    if MethodName.CORRECTIONS not in study.cfg.methods:
        return []
    cfg, entry = study.cfg, METHODS[MethodName.CORRECTIONS]
    assert entry.study_run is not None
    study.log(f"[{study.task}] correction loop ({cfg.correction_rounds} rounds)")
    loop = DaggerConfig(
        study.task,
        study.base / entry.study_run.folder,
        cfg.correction_rounds,
        cfg.correction_episodes,
        max_duration=cfg.trial_limit,
        train=TrainConfig(steps=cfg.adapter_steps),
    )
    state = run_dagger(loop, backbone, study.base / "dagger", log=study.log)
    return [
        (correction_method(row["round"]), Path(row["adapter"]))
        for row in sorted(state["rounds"], key=lambda row: row["round"])
        if row["round"] <= cfg.correction_rounds
    ]


def evaluate_the_methods(
    study: TaskStudy, backbone: Backbone, rounds: list[tuple[str, Path]]
) -> list[EvalResult]:
    """Each chosen method (every correction round its own entry) on the evaluation seeds; a
    method already evaluated is read back."""
    base, task, cfg, log = study.base, study.task, study.cfg, study.log
    plans = [
        (m, m.name, base / m.study_run.folder if m.needs_run and m.study_run else None)
        for m in study.chosen
        if m.name != MethodName.CORRECTIONS
    ]
    plans += [(METHODS[MethodName.CORRECTIONS], name, run) for name, run in rounds]
    results: list[EvalResult] = []
    for entry, name, run in plans:
        path = base / f"eval_{name}.json"
        stored = None
        if path.exists():
            stored = _load(path, task, name)
            if stored.trials == cfg.trials:
                results.append(stored)
                continue
            # Another --trials: the recorded trials are read back, only the missing ones run.
            log(f"[{task}] {name}: {stored.trials} trials on record, {cfg.trials} asked")
        for partial in sorted((base / "trials").glob(f"*_{name}.mcap{PARTIAL_SUFFIX}")):
            log(f"[{task}] {partial}: an interrupted trial, discarded and run again")
            partial.unlink()
        log(f"[{task}] evaluating {name} ({cfg.trials} trials)")
        settings = EvalSettings(
            task,
            cfg.trials,
            EVAL_SEED,
            base / "trials",
            max_duration=cfg.trial_limit,
            workers=cfg.workers,
            resume=True,
        )
        method = MethodRun(entry.name, _backbone_of(entry, base, backbone), run, name)

        def show(so_far: EvalResult, name: str = name) -> None:
            done = f"{so_far.trials} of {cfg.trials} trials"
            log(f"[{task}] {name}: {done}, {so_far.n_strict} strict so far")

        result = evaluate(method, settings, on_progress=show, executor=study.executor)
        if stored is not None:
            result = with_timings_of(result, stored)
        write_json_atomic(path, [result.to_dict(path.parent)])
        results.append(result)
        log(
            f"[{task}] {name}: strict {result.n_strict}/{result.trials}, "
            f"loose {result.n_loose}/{result.trials}"
        )
    return results


def evaluate_one(base: Path, task: str, cfg: StudyConfig, method: str) -> None:
    """One method's trials on one core, in a process of its own (``train_and_evaluate``)."""
    from study.methods.side_by_side import print_line

    one = replace(cfg, methods=(method,), workers=1)
    study = TaskStudy(task, base, one, print_line, None)
    evaluate_the_methods(study, make_backbone(f"lerobot:{base / BACKBONE_FOLDER}"), [])


def train_and_evaluate(study: TaskStudy) -> bool:
    """The methods' trainings and their trials as one schedule, side by side on the cores: a
    method's trials start on the core its training frees (the backbone's at once), while
    the other training goes on (``study.methods.side_by_side``). False when it does not
    apply (an executor places the work, the correction loop is asked, or one core or
    ``--workers 1``: then no more than ``--workers`` processes run at once)."""
    from study.methods.side_by_side import Work, print_line, run_side_by_side, slots

    runs = _study_runs(study)
    if study.executor is not None or MethodName.CORRECTIONS in study.cfg.methods:
        return False
    width = min(slots(len(runs) + len(study.chosen)), study.cfg.workers)
    if width < 2:
        return False
    works = [
        Work(
            run.folder,
            run.train,
            (replace(study.job(study.base / run.folder, run.residuals), log=print_line),),
        )
        for run in runs
    ]
    for method in study.chosen:
        needs = (method.study_run.folder,) if method.study_run is not None else ()
        args = (study.base, study.task, study.cfg, method.name)
        works.append(Work(f"eval {method.name}", evaluate_one, args, needs))
    run_side_by_side(works, width)
    return True


def run_study(out: Path, cfg: StudyConfig, log=print, executor: Executor | None = None) -> Path:
    """Run the study into ``out``; returns the tables' file. ``executor`` (default: local
    processes, ``cfg.workers``) runs the recordings and the trials; on a Ray cluster with a GPU
    the adapters train there (the other trainers are CPU-only and run here)."""
    out.mkdir(parents=True, exist_ok=True)
    results: list[EvalResult] = []
    for task in cfg.tasks:
        study = TaskStudy(task, out / task, cfg, log, executor)
        record_and_export(study)
        backbone = train_the_backbone(study)
        build_the_residuals(study, backbone)
        if not train_and_evaluate(study):  # else every result is on disk, read back below
            train_the_methods(study)
        rounds = correction_loop(study, backbone)
        results += evaluate_the_methods(study, backbone, rounds)
    tables = out / "tables.md"
    write_text_atomic(tables, render_report([r.to_dict() for r in results]))
    return tables


def _backbone_of(method: Method, base: Path, embedded: Backbone) -> Backbone:
    if method.backbone == BACKBONE_FOLDER:
        return embedded
    return make_backbone(f"lerobot:{base / method.backbone}")


def _load(path: Path, task: str, method: str) -> EvalResult:
    # The per-trial outcomes too: the report pairs methods seed by seed.
    return replace(read_result(path), task=task, method=method)
