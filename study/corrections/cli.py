"""The study's correction-loop subcommands: ``vtb record-policy`` and ``vtb dagger``.

Registered from :mod:`study.cli` (kept apart because that file is already at the project's
size limit). ``record-policy`` is the issue's ``vtb record --policy``: it is a command of its
own because building a policy needs the adapter, which the recorder must not import.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from adapter.train_config import TrainConfig
from core.errors import ConfigError, require_output
from dataset.backbones.registry import make_backbone
from study.corrections.dagger_config import DaggerConfig
from teleop.cli import describe, parse_size
from teleop.config import CameraConfig
from teleop.tasks.registry import DEFAULT_TASK, TASKS

if TYPE_CHECKING:
    from recorder.record import RecordedSummary

# torch, the simulation and the loop load inside the commands, after their input is checked:
# building the parser, and so ``vtb --help``, imports none of them.


def _cmd_record_policy(args: argparse.Namespace) -> int:
    TASKS.create(args.task)
    width, height = parse_size(args.camera_size)
    out = require_output("--out", args.out, may_exist=True, folder=True)
    from dataset.torch_threads import use_torch_threads
    from study.corrections.record_policy import PolicyRecording, operator_effort, record_policy

    use_torch_threads()
    job = PolicyRecording(
        task=args.task,
        backbone=make_backbone(args.policy),
        adapter_run=Path(args.adapter) if args.adapter else None,
        correct=args.correct,
        max_duration=args.limit,
        camera=CameraConfig(width=width, height=height),
        shadow=args.labeller == "operator",
    )

    def show(summary: RecordedSummary) -> None:
        print(f"{describe(summary.result)} -> {summary.path}", flush=True)

    summaries = record_policy(
        job,
        args.episodes,
        args.seed,
        out,
        skip_finished=args.resume,
        allow_unfinished=args.allow_unfinished,
        on_episode=show,
    )
    n = len(summaries)
    strict = sum(s.result.success_strict for s in summaries)
    line = f"{args.task}: {n} episodes in {out}: strict {strict}/{n}"
    if n and args.labeller:
        line += "; labelled in shadow on every frame (/operator/label)"
    elif n:
        count, fraction = operator_effort([s.path for s in summaries])
        line += f"; {count} interventions, {100 * fraction:.0f}% of the time intervened"
    print(line)
    return 0


def _cmd_dagger(args: argparse.Namespace) -> int:
    TASKS.create(args.task)
    if args.labeller == "operator":
        return args.operator_dagger(args)
    if args.start or args.retrain or args.keep:
        raise ConfigError("--from, --retrain and --keep go with --labeller operator")
    if not (args.backbone and args.adapter):
        raise ConfigError("--labeller corrections needs --backbone and --adapter")
    width, height = parse_size(args.camera_size)
    out = require_output("--out", args.out, may_exist=True, folder=True)
    from dataset.torch_threads import use_torch_threads
    from study.corrections.dagger import run_dagger

    use_torch_threads()
    cfg = DaggerConfig(
        task=args.task,
        adapter=Path(args.adapter),
        rounds=args.rounds,
        episodes=args.episodes,
        seed=args.seed,
        max_duration=args.limit,
        passive_weight=args.passive_weight,
        train=TrainConfig(steps=args.steps),
        camera=CameraConfig(width=width, height=height),
    )
    state = run_dagger(cfg, make_backbone(args.backbone), out, progress=not args.quiet)
    last = state["rounds"][-1]
    print(f"{out}: {len(state['rounds'])} rounds; the latest adapter is {last['adapter']}")
    return 0


def register(
    sub: argparse._SubParsersAction,
    operator_dagger: Callable[[argparse.Namespace], int],
) -> None:
    """``operator_dagger`` runs ``vtb dagger --labeller operator``: the loop is a collection
    recipe (:mod:`study.recipes`), above the study's stages, which sit above this package."""
    p = sub.add_parser(
        "record-policy",
        help="record policy rollouts with the operator riding the leader (--correct: it "
        "intervenes when the task stalls or goes wrong)",
        description="The policy drives the follower at 30 Hz as in vtb eval; the leader is "
        "servoed to the follower's command so the scripted operator's hand rides along and "
        "feels the contact. With --correct it steps in by its own judgement (visible cue, felt "
        "force, its plan; never hidden parameters) and the follower tracks policy + "
        "correction. Records /policy/command, /operator/correction and intervening. An "
        "episode ends at strict success, when the operator is done, or at --limit.",
    )
    p.add_argument("--task", default=DEFAULT_TASK, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument(
        "--policy", required=True, help="backbone SPEC as in vtb eval: lerobot:PATH, hold:H"
    )
    p.add_argument("--adapter", help="a train-adapter run folder (default: the backbone alone)")
    p.add_argument("--correct", action="store_true", help="the operator may intervene")
    p.add_argument(
        "--labeller",
        choices=("operator",),
        help="operator: it labels every frame in shadow (/operator/label) and never takes "
        "over (simulation only; not with --correct)",
    )
    p.add_argument("--episodes", type=int, default=1, help="number of episodes (default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--out", required=True, help="output folder (created if missing)")
    p.add_argument("--limit", type=float, default=40.0, help="s per episode (default 40)")
    p.add_argument("--camera-size", default="224x224", help="WxH of both cameras")
    p.add_argument("--resume", action="store_true", help="keep episodes already recorded")
    p.add_argument(
        "--allow-unfinished", action="store_true", help="accept runs trained fewer steps than asked"
    )
    p.set_defaults(func=_cmd_record_policy)
    p = sub.add_parser(
        "dagger",
        help="the correction loop: record corrected rollouts, export, residuals, retrain; "
        "round by round, resumable",
        description="Round r records --episodes corrected rollouts of the current policy "
        "(backbone + the adapter of round r-1), exports them, builds their residuals with the "
        "demonstrations' settings and trains a new adapter from the previous one's weights on "
        "the demonstrations plus every round's corrections. Rerunning with the same settings "
        "resumes (more --rounds continue the loop); OUT/dagger.json has the operator's effort "
        "per round.",
    )
    p.add_argument("--task", default=DEFAULT_TASK, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument(
        "--labeller",
        choices=("corrections", "operator"),
        default="corrections",
        help="corrections: the operator steps in on the policy's rollouts (default); "
        "operator: it labels every frame in shadow and never takes over, and each round "
        "retrains on demonstrations plus labelled rollouts (simulation only)",
    )
    p.add_argument("--backbone", help="backbone SPEC as in vtb eval (--labeller corrections)")
    p.add_argument("--adapter", help="adapter run trained on demonstrations (corrections)")
    p.add_argument(
        "--from",
        dest="start",
        metavar="STUDY/TASK",
        help="--labeller operator: round 0, a vtb benchmark or vtb recipe task folder",
    )
    p.add_argument(
        "--retrain",
        choices=("backbone", "adapter", "both"),
        help="--labeller operator: what each round retrains (default both)",
    )
    p.add_argument(
        "--keep",
        metavar="DIR",
        help="--labeller operator: keep each round's policy, evaluations and recording digests "
        "in DIR (a few MB a round, to commit), and restore from it a loop whose folders are "
        "gone (the same --from and --out paths)",
    )
    p.add_argument("--rounds", type=int, default=1, help="rounds (default 1)")
    p.add_argument("--episodes", type=int, default=20, help="corrected rollouts per round")
    p.add_argument("--out", required=True, help="loop folder (created, or resumed)")
    p.add_argument(
        "--seed", type=int, default=DaggerConfig.seed, help="seed of round 1's first rollout"
    )
    p.add_argument("--steps", type=int, default=TrainConfig().steps, help="training steps/round")
    p.add_argument("--limit", type=float, default=40.0, help="s per rollout (default 40)")
    p.add_argument(
        "--passive-weight",
        type=float,
        default=1.0,
        help="share of the uncorrected frames kept as targets (vtb residuals --passive-weight)",
    )
    p.add_argument("--camera-size", default="224x224", help="WxH of both cameras")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_cmd_dagger, operator_dagger=operator_dagger)
