"""Command-line subcommands of the study: ``vtb eval``, ``benchmark``, ``report`` and
``diagnose``; the trainings are in :mod:`study.training.cli`, the correction loop in
:mod:`study.corrections.cli`."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from adapter.force_update import ForceUpdate
from core.choices import choice_of
from core.errors import (
    ConfigError,
    Interrupted,
    OutputExistsError,
    require_output,
    require_plain_name,
    require_positive,
    require_seed,
)
from core.executors.factory import add_executor_arguments, executor_of
from core.partial import partial_path
from dataset.backbones.registry import make_backbone
from study.corrections import cli as corrections_cli
from study.demo_budget import require_demo_room
from study.evaluation.eval_result import (
    EvalResult,
    read_result,
    with_timings_of,
    write_partial_results,
    write_results,
)
from study.evaluation.resume_settings import (
    check_eval_resume,
    eval_settings,
    keep_trial_settings,
)
from study.evaluation.settings import TRIAL_LIMIT, EvalSettings, MethodRun
from study.methods.names import MethodName
from study.methods.registry import STUDY_METHODS
from study.recipes import cli as recipes_cli
from study.recipes.cli import add_pool_arguments, require_pool_init
from study.study_config import StudyConfig
from study.training import cli as train_cli
from teleop.tasks.registry import TASKS

if TYPE_CHECKING:
    from dataset.backbone import Backbone

# torch, the simulation and the study's stages load inside the commands, after their input is
# checked: building the parser, and so ``vtb --help``, imports none of them.


def _cmd_eval(args: argparse.Namespace) -> int:
    TASKS.create(args.task)
    require_positive("--trials", args.trials)
    require_seed("--seed", args.seed)
    require_positive("--workers", args.workers)
    require_positive("--limit", args.limit)
    if args.latency < 0:
        raise ConfigError(f"--latency must be 0 or more, got {args.latency}")
    if args.prefetch < 0:
        raise ConfigError(f"--prefetch must be 0 or more, got {args.prefetch}")
    if args.prefetch and args.latency:
        raise ConfigError("give --latency or --prefetch, not both")
    if args.method:
        require_plain_name("--method", args.method)
    chosen = [args.adapter, args.refiner, args.privileged_adapter, args.expert_at_contact or None]
    if sum(x is not None for x in chosen) > 1:
        raise ConfigError(
            "give at most one of --adapter, --refiner, --privileged-adapter, --expert-at-contact"
        )
    if args.force_update != ForceUpdate.TICK.value and args.adapter is None:
        raise ConfigError(f"--force-update {args.force_update} needs --adapter")
    json_path = require_output("--json", args.json)
    partial = partial_path(json_path)
    if partial.exists() and not args.resume:
        raise OutputExistsError(
            partial, "an interrupted evaluation is here; continue it with --resume"
        )
    out = require_output("--out", args.out, may_exist=True, folder=True)
    executor = executor_of(args)  # an unreachable --ray-address, before the backbone loads
    from dataset.torch_threads import use_torch_threads
    from study.evaluation.evaluate import evaluate

    use_torch_threads(args.workers)
    backbone = make_backbone(args.backbone)
    stored = eval_settings(args, backbone.id)
    earlier = None
    if partial.exists():  # only with --resume (checked above): the same eval, or refused
        check_eval_resume(partial, stored)
        earlier = read_result(partial)  # its trials' timings: their recordings keep none
    done = [0]

    def timed(result: EvalResult) -> EvalResult:
        return result if earlier is None else with_timings_of(result, earlier)

    def keep(result) -> None:
        done[0] = result.trials
        write_partial_results(timed(result), json_path, args.trials, stored)

    def show(outcome, policy) -> None:
        print(
            f"{args.task} seed {outcome.seed}: strict={outcome.strict} loose={outcome.loose} "
            f"duration={outcome.duration:.1f} s -> {outcome.file}",
            flush=True,
        )

    settings = EvalSettings(
        args.task,
        args.trials,
        args.seed,
        out,
        latency_ticks=args.latency,
        prefetch_ticks=args.prefetch,
        max_duration=args.limit,
        workers=args.workers,
        resume=args.resume,
        allow_unfinished=args.allow_unfinished,
        discard_interrupted=args.resume,
    )
    try:
        with executor:
            method = _eval_method(args, backbone)
            result = evaluate(
                method,
                settings,
                on_trial=show,
                on_progress=keep,
                executor=executor,
                on_start=lambda: keep_trial_settings(
                    out, args.task, method.table_name, stored, args.resume
                ),
            )
    except KeyboardInterrupt as exc:
        kept = "no trial finished"
        if done[0]:
            kept = f"{done[0]} of {args.trials} trials kept in {partial}"
        raise Interrupted.of(exc, f"{kept}; continue with --resume") from None
    result = timed(result)
    write_results([result], json_path)
    partial.unlink(missing_ok=True)
    rho = "-" if result.rho_sl is None else f"{100 * result.rho_sl:.0f}%"
    print(
        f"{result.method} on {args.task}: SR_strict {100 * result.sr_strict:.0f}%, "
        f"SR_loose {100 * result.sr_loose:.0f}%, rho_sl {rho} ({result.trials} trials) "
        f"-> {json_path}"
    )
    return 0


def _eval_method(args: argparse.Namespace, backbone: Backbone) -> MethodRun:
    """The method ``vtb eval``'s flags name (at most one of them is given: checked before)."""
    from dataset.force_state import reads_force

    if args.adapter is not None:
        chunk = args.force_update == ForceUpdate.CHUNK.value
        method = MethodName.CHUNK_FORCE if chunk else MethodName.VT_BRIDGE
        run = args.adapter
    elif args.refiner is not None:
        method, run = MethodName.REFINER, args.refiner
    elif args.privileged_adapter is not None:
        method, run = MethodName.PRIVILEGED, args.privileged_adapter
    elif args.expert_at_contact:
        method, run = MethodName.EXPERT_AT_CONTACT, None
    else:
        force = reads_force(backbone.state_names)
        method, run = (MethodName.FORCE_BACKBONE if force else MethodName.BACKBONE), None
    return MethodRun(method, backbone, run, args.method)


def _cmd_report(args: argparse.Namespace) -> int:
    require_output("--out", args.out)
    if args.scaling_figure is not None:
        require_output("--scaling-figure", args.scaling_figure)
    from study.analysis.report import write_report

    against = None if args.against is None else tuple(args.against)
    written = write_report(
        args.files, args.out, against, args.scaling_figure, backbones=args.backbones
    )
    for path in written:
        print(f"wrote {path}")
    return 0


def _cmd_diagnose(args: argparse.Namespace) -> int:
    from study.analysis.diagnose import run_diagnose

    print(run_diagnose(args.trials, args.out), end="")
    if args.out:
        print(f"wrote {args.out}")
    return 0


def _cmd_benchmark(args: argparse.Namespace) -> int:
    for task in args.tasks:
        TASKS.create(task)
    require_output("--out", args.out, may_exist=True, folder=True)
    cfg = StudyConfig(
        tasks=tuple(args.tasks),
        demos=args.demos,
        trials=args.trials,
        backbone_steps=args.backbone_steps,
        adapter_steps=args.adapter_steps,
        refiner_steps=args.refiner_steps,
        workers=args.workers,
        trial_limit=args.trial_limit,
        methods=tuple(args.methods),
        correction_rounds=args.correction_rounds,
        correction_episodes=args.correction_episodes,
        policy=args.policy,
        demo_seed=args.demo_seed,
        init=args.init,
        peft=args.peft,
    )
    require_pool_init(cfg)
    require_demo_room("--demos", cfg.demos, len(cfg.tasks), Path(args.out))
    from dataset.torch_threads import use_torch_threads
    from study.benchmark import run_study

    use_torch_threads()  # the trainings run here, alone; trial workers set their own share
    with executor_of(args) as executor:
        tables = run_study(Path(args.out), cfg, executor=executor)
    print(tables.read_text())
    print(f"wrote {tables}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    corrections_cli.register(sub, recipes_cli.operator_dagger_command)  # record-policy, dagger
    train_cli.register(sub)  # train-backbone, train-privileged-adapter, train-refiner
    recipes_cli.register(sub)  # recipe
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
    p.add_argument(
        "--privileged-adapter",
        metavar="RUN",
        help="PRIVILEGED bound: a run of vtb train-privileged-adapter, given each trial's "
        "hidden parameters (method privileged-residual)",
    )
    p.add_argument(
        "--expert-at-contact",
        action="store_true",
        help="bound: the backbone until first contact, then the scripted operator through a "
        "leader (method expert-at-contact)",
    )
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--seed", type=int, default=100000)
    p.add_argument("--out", required=True, help="folder for the trial recordings")
    p.add_argument("--json", required=True, help="results file; must not exist")
    p.add_argument(
        "--method",
        default="",
        help="name in the tables (default: the method's: backbone, or force-backbone for a "
        f"backbone trained --with-force, {MethodName.VT_BRIDGE}, {MethodName.REFINER}, "
        f"{MethodName.PRIVILEGED} or {MethodName.EXPERT_AT_CONTACT})",
    )
    p.add_argument("--latency", type=int, default=0, help="backbone latency in 30 Hz ticks")
    p.add_argument(
        "--prefetch",
        type=int,
        default=0,
        metavar="TICKS",
        help="ask for the next chunk this many 30 Hz ticks before the current one ends, in a "
        "thread beside the control loop, so that a slow backbone does not stall it (default 0: "
        "at the chunk's end, inline)",
    )
    p.add_argument(
        "--force-update",
        choices=[f.value for f in ForceUpdate],
        default=ForceUpdate.TICK.value,
        help="how often the adapter reads the force window: every 30 Hz tick (the method), or "
        f"once at each chunk's start (a diagnostic; method {MethodName.CHUNK_FORCE})",
    )
    p.add_argument("--workers", type=int, default=1, help="trials run in this many processes")
    add_executor_arguments(p)
    p.add_argument("--limit", type=float, default=TRIAL_LIMIT, help="s per trial (the paper: 90)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted eval: trials already recorded in --out are read back, an "
        "interrupted trial is run again",
    )
    p.add_argument(
        "--allow-unfinished",
        action="store_true",
        help="evaluate a backbone or run trained fewer steps than asked (refused otherwise)",
    )
    p.set_defaults(func=_cmd_eval)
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
    add_pool_arguments(p, defaults)
    p.add_argument("--trials", type=int, default=defaults.trials)
    p.add_argument("--backbone-steps", type=int, default=defaults.backbone_steps)
    p.add_argument("--adapter-steps", type=int, default=defaults.adapter_steps)
    p.add_argument("--refiner-steps", type=int, default=defaults.refiner_steps)
    p.add_argument("--workers", type=int, default=defaults.workers)
    p.add_argument("--trial-limit", type=float, default=defaults.trial_limit, help="s per trial")
    add_executor_arguments(p)
    p.add_argument(
        "--methods",
        nargs="+",
        default=list(defaults.methods),
        type=choice_of(STUDY_METHODS, "method"),
        metavar="METHOD",
        help=f"methods to train and evaluate, of: {', '.join(STUDY_METHODS)} (default all but "
        "vt-bridge+corrections; privileged-residual and expert-at-contact are bounds, "
        "privileged-residual reads hidden parameters)",
    )
    p.add_argument(
        "--correction-rounds",
        type=int,
        default=defaults.correction_rounds,
        help="rounds of the correction loop for vt-bridge+corrections (vtb dagger)",
    )
    p.add_argument(
        "--correction-episodes",
        type=int,
        default=defaults.correction_episodes,
        help="corrected rollouts per round for vt-bridge+corrections",
    )
    p.set_defaults(func=_cmd_benchmark)
    p = sub.add_parser("report", help="render the paper's two tables from eval JSON files")
    p.add_argument("files", nargs="+", help="JSON files written by vtb eval")
    p.add_argument("--out", required=True, help="Markdown file; must not exist")
    p.add_argument(
        "--against",
        nargs="+",
        metavar="METHOD",
        help="pair every method against each of these (default: backbone)",
    )
    p.add_argument(
        "--scaling-figure",
        metavar="PNG",
        help="also draw strict success against the number of plain demonstrations (recipe "
        "entries at two counts or more); must not exist",
    )
    p.add_argument(
        "--backbones",
        action="store_true",
        help="instead of the study's tables, from vtb recipe's entries: per recipe, the "
        "backbone x method table (the backbone alone, the VLA-Touch refiner, VT-Bridge per "
        "--policy; task columns; strict k/n with Wilson 95%% and exact McNemar against the "
        "same policy's backbone; average), each backbone's parameters, training time, "
        "inference per chunk and the adapter's added time (n/a where the entries do not "
        "record them), and the two-pool protocol (a claim shown only when the pooled test "
        "has p < 0.05 and both pools of demonstrations, e.g. demo seeds 1000 and 3000, "
        "point the same way)",
    )
    p.set_defaults(func=_cmd_report)
    p = sub.add_parser(
        "diagnose",
        help="why each recorded trial failed: missed, under-force, over-force, timeout",
        description="Classifies each trial recording (success, missed, under-force, over-force, "
        "timeout, other) and prints a Markdown table of causes per method and task and one row "
        "per trial. Analysis only: it reads the hidden parameters and the true contact force "
        "from the recordings, which no policy sees.",
    )
    p.add_argument("trials", nargs="+", help="trial MCAP files or folders of them")
    p.add_argument("--out", help="also write the Markdown here; must not exist")
    p.set_defaults(func=_cmd_diagnose)
