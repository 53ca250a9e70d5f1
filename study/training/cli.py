"""Command-line subcommands of the study's trainings: ``vtb train-backbone``,
``pretrain-backbone``, ``train-privileged-adapter`` and ``train-refiner``."""

from __future__ import annotations

import argparse
import json

from adapter.cli import check_run_output
from adapter.train_config import TrainConfig
from core.errors import require_output
from core.run.processes import add_processes_flag
from core.run.settings_check import given_or, given_settings
from dataset.lerobot_root import require_dataset
from study.training.backbone_train_config import BackboneTrainConfig
from study.training.backbones.registry import BACKBONE_POLICIES, DEFAULT_POLICY

# torch, lerobot and the trainings load inside the commands, after the output is checked:
# building the parser, and so ``vtb --help``, imports none of them.


_GIVEN = {"batch_size": "batch_size", "seed": "seed", "policy": "policy", "processes": "processes"}
"""The settings a resumed training refuses to change (``core.run.settings_check``)."""


def _cmd_train_backbone(args: argparse.Namespace) -> int:
    require_output("--out", args.out, may_exist=args.resume)
    policy = BACKBONE_POLICIES.create(given_or(args.policy, DEFAULT_POLICY))
    d = BackboneTrainConfig()
    cfg = BackboneTrainConfig(
        steps=given_or(args.steps, policy.default_steps),
        batch_size=given_or(args.batch_size, d.batch_size),
        seed=given_or(args.seed, d.seed),
        with_force=args.with_force,
        policy=policy.name,
        init=args.init,
        peft=args.peft,
        lora_rank=given_or(args.lora_rank, d.lora_rank),
        processes=_processes(args),
    )  # --peft without --init is refused here
    if args.init is not None:
        from study.training.backbone_init import require_init

        require_init(args.init, policy.name)
    from dataset.torch_threads import use_torch_threads
    from study.training.train_backbone import train_backbone

    use_torch_threads()
    flags = {"init": "init", "lora_rank": "lora_rank"}
    summary = train_backbone(
        args.root,
        args.out,
        cfg,
        given=given_settings(args, {**_GIVEN, **flags})
        | ({"with_force"} if args.with_force else set())
        | ({"peft"} if args.peft else set()),
        repo_id=args.repo_id,
        progress=not args.quiet,
        resume=args.resume,
    )
    print(f"{args.out}: {json.dumps(summary)}; use it as --backbone lerobot:{args.out}")
    return 0


def _cmd_pretrain_backbone(args: argparse.Namespace) -> int:
    from study.training.pretrain_backbone import PRETRAIN_STEPS, require_language_policy

    require_output("--out", args.out, may_exist=args.resume)
    require_language_policy(args.policy or "smolvla")
    d = BackboneTrainConfig()
    cfg = BackboneTrainConfig(
        steps=given_or(args.steps, PRETRAIN_STEPS),
        batch_size=given_or(args.batch_size, d.batch_size),
        seed=given_or(args.seed, d.seed),
        policy=args.policy or "smolvla",
        processes=_processes(args),
    )
    for root in args.roots:
        require_dataset(root, whole=False)
    from dataset.torch_threads import use_torch_threads
    from study.training.pretrain_backbone import pretrain_backbone

    use_torch_threads()
    summary = pretrain_backbone(
        args.roots,
        args.out,
        cfg,
        given=given_settings(args, _GIVEN),
        repo_id=args.repo_id,
        progress=not args.quiet,
        resume=args.resume,
    )
    print(
        f"{args.out}: {json.dumps(summary)}; fine-tune it with vtb train-backbone EXPORT "
        f"--policy {cfg.policy} --init {args.out} --peft, or try it zero-shot as --backbone "
        f"lerobot:{args.out}"
    )
    return 0


def _cmd_train_privileged(args: argparse.Namespace) -> int:
    check_run_output(args.out, args.resume)
    from dataset.torch_threads import use_torch_threads
    from study.training.train_privileged import LABEL, train_privileged_adapter

    use_torch_threads()
    metrics = train_privileged_adapter(
        args.residuals,
        args.out,
        TrainConfig(
            steps=args.steps, seed=given_or(args.seed, 0), processes=given_or(args.processes, 1)
        ),
        hidden=args.hidden,
        given=given_settings(args, {"seed": "seed", "processes": "processes"}),
        resume=args.resume,
        progress=not args.quiet,
    )
    print(f"{args.out} ({LABEL}): {json.dumps(metrics)}")
    return 0


def _cmd_train_refiner(args: argparse.Namespace) -> int:
    check_run_output(args.out, args.resume)
    from dataset.torch_threads import use_torch_threads
    from study.training.train_refiner import RefinerTrainConfig, train_refiner

    use_torch_threads()
    metrics = train_refiner(
        args.residuals,
        args.out,
        RefinerTrainConfig(
            steps=args.steps, seed=given_or(args.seed, 0), processes=given_or(args.processes, 1)
        ),
        given=given_settings(args, {"seed": "seed", "processes": "processes"}),
        resume=args.resume,
        progress=not args.quiet,
    )
    print(f"{args.out}: {json.dumps(metrics)}")
    return 0


def _processes(args: argparse.Namespace) -> int:
    """``--processes``, or one per core the command may use."""
    if args.processes is not None:
        return args.processes
    from dataset.torch_threads import training_processes

    return training_processes()


def _add_run_flags(p: argparse.ArgumentParser, processes: int | None = None) -> None:
    add_processes_flag(p, default=processes)
    p.add_argument(
        "--resume", action="store_true", help="continue an interrupted checkpoint in --out"
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar: a line at each checkpoint instead"
    )


def register(sub: argparse._SubParsersAction) -> None:
    d = BackboneTrainConfig()
    p = sub.add_parser(
        "train-backbone",
        help="train a backbone policy from scratch or from a pretrained one (default: the "
        "embedded small lerobot ACT)",
        description="lerobot's own policy of the chosen type, sized for this CPU. Inputs: joint "
        "state and visible scene state only (SmolVLA: the cameras, the joint state and the "
        "instruction); chunk size 50; no hub weights. --init starts from a checkpoint of "
        "vtb pretrain-backbone (all of it trained, or with --peft LoRA adapters alone). The "
        "result is a lerobot checkpoint for --backbone lerobot:CKPT.",
    )
    p.add_argument("root", help="LeRobot dataset made by vtb export")
    p.add_argument("--out", required=True, help="checkpoint folder; must not exist unless --resume")
    # Defaults are None so that --resume knows which were given (and refuses other values).
    p.add_argument(
        "--policy",
        choices=BACKBONE_POLICIES.names(),
        help=f"lerobot policy type (default {DEFAULT_POLICY})",
    )
    p.add_argument("--steps", type=int, help="default: the policy's (6000)")
    p.add_argument("--batch-size", type=int, help=f"default {d.batch_size}")
    p.add_argument("--seed", type=int, help="default 0")
    p.add_argument("--repo-id", default="local/vtb")
    p.add_argument(
        "--with-force",
        action="store_true",
        help="the force-backbone baseline: the estimated wrench and external joint torques "
        "join the joint state in observation.state (21 dims)",
    )
    p.add_argument(
        "--init",
        metavar="PRETRAINED_DIR",
        help="start from this checkpoint of the same --policy (vtb pretrain-backbone's), on an "
        "export with its features, instead of from scratch",
    )
    p.add_argument(
        "--peft",
        action="store_true",
        help="with --init: train LoRA adapters alone through lerobot's use_peft path (peft), "
        "the pretrained weights frozen",
    )
    p.add_argument("--lora-rank", type=int, help=f"LoRA's rank with --peft (default {d.lora_rank})")
    _add_run_flags(p)
    p.set_defaults(func=_cmd_train_backbone)
    p = sub.add_parser(
        "pretrain-backbone",
        help="pretrain one language-conditioned policy (SmolVLA) on several tasks' exports, "
        "to fine-tune per task with vtb train-backbone --init [--peft]",
        description="One policy from scratch on every export given (a task's export each, "
        "plain and disturbed alike); the instruction names the task. A multi-task policy reads "
        "what every export shares: the cameras and the joint state (each task's visible scene "
        "state differs, and is not read); the normalisation is the exports' pooled statistics. "
        "Checkpoints, SIGINT and --resume as vtb train-backbone. docs/pretraining.md says how "
        "to record the data and how long it takes.",
    )
    p.add_argument("roots", nargs="+", metavar="EXPORT", help="LeRobot datasets made by vtb export")
    p.add_argument("--out", required=True, help="checkpoint folder; must not exist unless --resume")
    p.add_argument(
        "--policy",
        choices=BACKBONE_POLICIES.names(),
        help="a policy that reads the instruction (default smolvla)",
    )
    p.add_argument(
        "--steps",
        type=int,
        help="default 30000: 1.7 h at 5 steps/s on an idle machine, 7-9 h beside a running "
        "study (docs/pretraining.md)",
    )
    p.add_argument("--batch-size", type=int, help=f"default {d.batch_size}")
    p.add_argument("--seed", type=int, help="default 0")
    p.add_argument("--repo-id", default="local/vtb")
    _add_run_flags(p)
    p.set_defaults(func=_cmd_pretrain_backbone)
    p = sub.add_parser(
        "train-privileged-adapter",
        help="PRIVILEGED bound: train the residual adapter with each episode's hidden contact "
        "parameters as an extra input (never deployable)",
        description="PRIVILEGED: it reads hidden simulation parameters, so it is a bound, never "
        "a deployable policy. The same adapter and training loop as train-adapter; the hidden "
        "parameters come from RES/hidden.json, built from the source recordings when missing.",
    )
    p.add_argument("residuals", help="residual dataset made by vtb residuals")
    p.add_argument("--out", required=True, help="run folder (must not exist unless --resume)")
    p.add_argument("--steps", type=int, default=TrainConfig().steps)
    p.add_argument("--hidden", help="hidden-parameter table (default RES/hidden.json)")
    p.add_argument("--seed", type=int, help="default 0")
    _add_run_flags(p, processes=1)
    p.set_defaults(func=_cmd_train_privileged)
    p = sub.add_parser(
        "train-refiner",
        help="train the VLA-Touch-style chunk refiner (a baseline) on a residual dataset",
    )
    p.add_argument("residuals", help="residual dataset made by vtb residuals")
    p.add_argument("--out", required=True, help="run folder (must not exist unless --resume)")
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--seed", type=int, help="default 0")
    _add_run_flags(p, processes=1)
    p.set_defaults(func=_cmd_train_refiner)
