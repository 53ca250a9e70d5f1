"""Command-line subcommands of the dataset package: ``vtb export`` (and ``vtb residuals``)."""

from __future__ import annotations

import argparse
import sys

from core.errors import require_output, require_positive
from dataset.backbones.registry import BACKBONE_KINDS, backbone_factory
from dataset.lerobot_root import require_dataset
from dataset.residuals.choices import Space, Target
from dataset.video_codecs import CODECS

# lerobot, torch and the robot model load inside the commands, after their input is checked:
# building the parser, and so ``vtb --help``, imports none of them.


def _cmd_export(args: argparse.Namespace) -> int:
    require_output("--out", args.out, may_exist=True, folder=True)
    if args.workers is not None:
        require_positive("--workers", args.workers)
    from dataset.quality.curation import curation
    from dataset.quality.outliers import require_iqr

    require_iqr(args.iqr)
    chosen = curation(args.where, args.exclude, args.iqr)  # before any recording is read
    from dataset.export import export

    report = export(
        args.inputs,
        args.out,
        repo_id=args.repo_id,
        codec=args.codec,
        include_incomplete=args.include_incomplete,
        state_with_force=args.state_with_force,
        log=lambda line: print(line, file=sys.stderr),
        progress=not args.quiet,
        quiet=args.quiet,
        workers=args.workers,
        curation=chosen,
    )
    if args.quiet:
        return 0
    left_out = f", excluded {len(report.excluded)}" if chosen.active else ""
    print(
        f"{report.root}: added {len(report.added)} episodes ({report.frames} frames), "
        f"skipped {len(report.skipped)} files{left_out}"
    )
    return 0


def _cmd_residuals(args: argparse.Namespace) -> int:
    from dataset.residuals.config import ResidualConfig  # numpy

    config = ResidualConfig(
        target=Target(args.target),
        space=Space(args.space),
        window=args.window,
        horizon=args.horizon,
        stride=args.stride,
        latency=args.latency,
        passive_weight=args.passive_weight,
    )
    require_output("--out", args.out)  # before the backbone loads
    factory, argument = backbone_factory(args.backbone)  # an unknown kind, before the dataset
    config.require_corrections(args.root, require_dataset(args.root).get("features", {}))
    from dataset.residuals.build import build_residuals
    from dataset.torch_threads import use_torch_threads

    use_torch_threads()
    backbone = factory(argument)
    manifest = build_residuals(
        args.root,
        backbone,
        args.out,
        config,
        repo_id=args.repo_id,
        progress=not args.quiet,
        log=lambda line: None,
    )
    counts = manifest["counts"]
    print(
        f"{args.out}: {counts['samples']} samples ({counts['contact_samples']} in contact) "
        f"from {counts['episodes']} episodes, backbone {manifest['backbone']}"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="convert MCAP recordings into a LeRobot v3.0 dataset (offline)",
        description="Builds in a temporary folder beside ROOT and moves it into place after "
        "finalize. An existing ROOT gets only the recordings it does not hold yet. Corrupt "
        "files are skipped with a message; so are incomplete or failed episodes unless "
        "--include-incomplete.",
    )
    p.add_argument("inputs", nargs="+", help="MCAP files or folders")
    p.add_argument("--out", required=True, help="dataset root (created or appended to)")
    p.add_argument("--repo-id", default="local/vtb", help="LeRobot repo id (default local/vtb)")
    p.add_argument("--codec", choices=CODECS, default="h264", help="video codec (default h264)")
    p.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also export incomplete and failed episodes",
    )
    p.add_argument(
        "--state-with-force",
        action="store_true",
        help="observation.state = joints, gripper, wrench (6) and external joint torques (7), "
        "21 named dims, so stock lerobot policies see force; the separate features stay",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="a new dataset is written in this many parts side by side, then joined "
        "(default: one per CPU core this process may use); an append is written in one",
    )
    p.add_argument(
        "--where",
        metavar="EXPR",
        help='keep only the recordings whose vtb inspect metrics match EXPR, e.g. "strict and '
        'not flags", "peak_force < 60"; the others, and why, go into meta/vtb_sources.json',
    )
    p.add_argument(
        "--exclude",
        metavar="FILE",
        help="leave out the recordings FILE lists (EPISODE_ID [reason] per line, # comments)",
    )
    p.add_argument(
        "--iqr",
        type=float,
        default=1.5,
        help="IQR multiplier of the outlier flags --where sees (default 1.5)",
    )
    p.add_argument(
        "--quiet",
        action="store_true",
        help="print only errors: unreadable files skipped, leftovers removed; no progress, "
        "no summary, no encoder or library logs",
    )
    p.set_defaults(func=_cmd_export)
    p = sub.add_parser(
        "residuals",
        help="run a frozen backbone over an exported dataset and store residual "
        "targets for the adapter",
        description="A chunk predicted from the observation at frame t has step k at frame "
        "t + latency + k; its target is a_target - a_k there, zero off contact (estimated force "
        "above 3 N starts contact, below 1.5 N ends it). Force windows end at the sample's frame "
        "and repeat the first reading before the episode start.",
    )
    p.add_argument("root", help="LeRobot dataset made by vtb export")
    p.add_argument(
        "--backbone",
        required=True,
        help=f"KIND:ARG, kinds: {', '.join(BACKBONE_KINDS.names())} "
        "(lerobot:PATH to a policy checkpoint, hold:H holds the state)",
    )
    p.add_argument("--out", required=True, help="residual dataset folder; must not exist")
    p.add_argument("--target", choices=[t.value for t in Target], default="desired")
    p.add_argument("--space", choices=[s.value for s in Space], default="joint")
    p.add_argument("--window", type=int, default=50, help="force readings per window")
    p.add_argument("--horizon", type=int, default=50, help="chunk length H")
    p.add_argument("--stride", type=int, default=1, help="frames between chunk starts")
    p.add_argument("--latency", type=int, default=0, help="frames of inference latency")
    p.add_argument(
        "--passive-weight",
        type=float,
        default=1.0,
        help="correction exports: share of the frames the operator did not correct kept as "
        "targets (0 = corrections only, 1 = all, the default); intervened frames always kept",
    )
    p.add_argument("--repo-id", default="local/vtb")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_residuals)
