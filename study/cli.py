"""Command-line subcommands of the study: ``vtb train-backbone``, ``eval``, ``train-refiner``,
``benchmark`` and ``report``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from dataset.backbones.registry import make_backbone
from study.benchmark import StudyConfig, run_study
from study.evaluate import TRIAL_LIMIT, evaluate, write_results
from study.report import write_report
from study.train_backbone import BackboneTrainConfig, train_backbone
from teleop.errors import ConfigError, OutputExistsError
from teleop.tasks.registry import TASKS


def _cmd_train_backbone(args: argparse.Namespace) -> int:
    summary = train_backbone(
        args.root,
        args.out,
        BackboneTrainConfig(steps=args.steps, batch_size=args.batch_size, seed=args.seed),
        repo_id=args.repo_id,
        progress=not args.quiet,
    )
    print(f"{args.out}: {json.dumps(summary)}; use it as --backbone lerobot:{args.out}")
    return 0


def _cmd_eval(args: argparse.Namespace) -> int:
    TASKS.create(args.task)
    if args.trials < 1:
        raise ConfigError(f"--trials must be at least 1, got {args.trials}")
    if args.adapter and args.refiner:
        raise ConfigError("give --adapter (VT-Bridge) or --refiner (the baseline), not both")
    json_path = Path(args.json)
    if json_path.exists():
        raise OutputExistsError(json_path)
    backbone = make_backbone(args.backbone)

    def show(outcome, policy) -> None:
        print(
            f"{args.task} seed {outcome.seed}: strict={outcome.strict} loose={outcome.loose} "
            f"duration={outcome.duration:.1f} s -> {outcome.file}",
            flush=True,
        )

    result = evaluate(
        args.task,
        backbone,
        args.adapter,
        args.trials,
        args.seed,
        Path(args.out),
        method=args.method,
        latency_ticks=args.latency,
        on_trial=show,
        refiner_run=args.refiner,
        workers=args.workers,
        max_duration=args.limit,
    )
    write_results([result], json_path)
    rho = "-" if result.rho_sl is None else f"{100 * result.rho_sl:.0f}%"
    print(
        f"{result.method} on {args.task}: SR_strict {100 * result.sr_strict:.0f}%, "
        f"SR_loose {100 * result.sr_loose:.0f}%, rho_sl {rho} ({result.trials} trials) "
        f"-> {json_path}"
    )
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    print(f"wrote {write_report(args.files, args.out)}")
    return 0


def _cmd_train_refiner(args: argparse.Namespace) -> int:
    from study.train_refiner import RefinerTrainConfig, train_refiner

    metrics = train_refiner(
        args.residuals,
        args.out,
        RefinerTrainConfig(steps=args.steps, seed=args.seed),
        progress=not args.quiet,
    )
    print(f"{args.out}: {json.dumps(metrics)}")
    return 0


def _cmd_benchmark(args: argparse.Namespace) -> int:
    for task in args.tasks:
        TASKS.create(task)
    cfg = StudyConfig(
        tasks=tuple(args.tasks),
        demos=args.demos,
        trials=args.trials,
        backbone_steps=args.backbone_steps,
        adapter_steps=args.adapter_steps,
        refiner_steps=args.refiner_steps,
        workers=args.workers,
        trial_limit=args.trial_limit,
    )
    tables = run_study(Path(args.out), cfg)
    print(tables.read_text())
    print(f"wrote {tables}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train-backbone",
        help="train the embedded default backbone (a small lerobot ACT, CPU)",
        description="Inputs: joint state and visible scene state only; chunk size 50; no hub, "
        "no pretrained weights. The result is a lerobot checkpoint for --backbone lerobot:CKPT.",
    )
    p.add_argument("root", help="LeRobot dataset made by vtb export")
    p.add_argument("--out", required=True, help="checkpoint folder; must not exist")
    p.add_argument("--steps", type=int, default=BackboneTrainConfig().steps)
    p.add_argument("--batch-size", type=int, default=BackboneTrainConfig().batch_size)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--repo-id", default="local/vtb")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_train_backbone)
    p = sub.add_parser(
        "eval",
        help="closed-loop trials of a backbone (with --adapter: VT-Bridge) on the "
        "follower, each recorded to MCAP",
        description="No leader; trials use seeds S..S+N-1 (keep them apart from training "
        "seeds), a 90 s limit, and stop early at strict success.",
    )
    p.add_argument("--task", required=True, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument("--backbone", required=True, help="lerobot:PATH or hold[:H]")
    p.add_argument("--adapter", help="adapter run folder (VT-Bridge); omit for the backbone alone")
    p.add_argument("--refiner", help="chunk-refiner run folder (the VLA-Touch-style baseline)")
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--seed", type=int, default=100000)
    p.add_argument("--out", required=True, help="folder for the trial recordings")
    p.add_argument("--json", required=True, help="results file; must not exist")
    p.add_argument("--method", default="", help="name in the tables (default vt-bridge/backbone)")
    p.add_argument("--latency", type=int, default=0, help="backbone latency in 30 Hz ticks")
    p.add_argument("--workers", type=int, default=1, help="trials run in this many processes")
    p.add_argument("--limit", type=float, default=TRIAL_LIMIT, help="s per trial (the paper: 90)")
    p.set_defaults(func=_cmd_eval)
    p = sub.add_parser(
        "train-refiner",
        help="train the VLA-Touch-style chunk refiner (a baseline) on a residual dataset",
    )
    p.add_argument("residuals", help="residual dataset made by vtb residuals")
    p.add_argument("--out", required=True, help="run folder; must not exist")
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_train_refiner)
    defaults = StudyConfig()
    p = sub.add_parser(
        "benchmark",
        help="the paper's study end to end: demos, export, backbone, residuals, "
        "adapters, evaluation, tables (hours at full scale)",
        description="Each stage is skipped when its output already exists in --out.",
    )
    p.add_argument("--out", required=True, help="study folder (resumed if it exists)")
    p.add_argument("--tasks", nargs="+", default=list(defaults.tasks))
    p.add_argument("--demos", type=int, default=defaults.demos)
    p.add_argument("--trials", type=int, default=defaults.trials)
    p.add_argument("--backbone-steps", type=int, default=defaults.backbone_steps)
    p.add_argument("--adapter-steps", type=int, default=defaults.adapter_steps)
    p.add_argument("--refiner-steps", type=int, default=defaults.refiner_steps)
    p.add_argument("--workers", type=int, default=defaults.workers)
    p.add_argument("--trial-limit", type=float, default=defaults.trial_limit, help="s per trial")
    p.set_defaults(func=_cmd_benchmark)
    p = sub.add_parser("report", help="render the paper's two tables from eval JSON files")
    p.add_argument("files", nargs="+", help="JSON files written by vtb eval")
    p.add_argument("--out", required=True, help="Markdown file; must not exist")
    p.set_defaults(func=_cmd_report)
