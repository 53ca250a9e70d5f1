"""Command-line subcommands of the adapter: ``vtb train-adapter``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from adapter.train_config import TrainConfig
from core.errors import ConfigError, InputFileError, require_output
from core.run.processes import add_processes_flag
from core.run.settings_check import given_or, given_settings

# torch and the training load inside the command, after the run folder is checked: building
# the parser, and so ``vtb --help``, imports none of them.


def _device(name: str) -> str:
    import torch

    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError("--device cuda asked for, but no CUDA device is available")
    if name != "cpu" and not name.startswith("cuda"):
        raise ConfigError(f"unknown device {name!r}; known: auto, cpu, cuda, cuda:N")
    return name


def batch_chunks(batch_size: int, steps_per_chunk: int) -> int:
    """Chunks per batch for ``--batch-size`` samples, a positive multiple of the steps drawn
    per chunk (refused otherwise, rather than rounded)."""
    if batch_size < steps_per_chunk or batch_size % steps_per_chunk:
        raise ConfigError(
            f"--batch-size must be a positive multiple of {steps_per_chunk} (samples drawn per "
            f"chunk), got {batch_size}"
        )
    return batch_size // steps_per_chunk


def check_run_output(out: str, resume: bool) -> None:
    """``--out`` is a new run folder in an existing folder, or an existing run to resume."""
    require_output("--out", out, may_exist=resume)
    if resume and not (Path(out) / "config.json").is_file():
        raise InputFileError(out, "nothing to resume (no config.json)")


def _cmd_train(args: argparse.Namespace) -> int:
    defaults = TrainConfig()
    check_run_output(args.out, args.resume)
    from dataset.torch_threads import use_torch_threads

    use_torch_threads()
    device = _device(args.device)
    given = given_settings(
        args, {"lr": "lr", "contact_weight": "contact_weight", "seed": "seed",
               "batch_size": "chunks_per_batch", "processes": "processes"},
    )  # fmt: skip
    cfg = TrainConfig(
        steps=args.steps,
        chunks_per_batch=batch_chunks(given_or(args.batch_size, 128), defaults.steps_per_chunk),
        seed=given_or(args.seed, defaults.seed),
        device=device,
        contact_weight=given_or(args.contact_weight, defaults.contact_weight),
        lr=given_or(args.lr, defaults.lr),
        processes=given_or(args.processes, defaults.processes),
    )
    if args.init is not None and args.resume:
        raise ConfigError("give --init or --resume, not both (a resumed run has its weights)")
    from adapter.train import train_adapter
    from core.run.run_status import refuse_unfinished

    if args.init is not None:
        refuse_unfinished(args.init, "--init", allow_flag=False)
    metrics = train_adapter(
        args.residuals,
        args.out,
        cfg,
        resume=args.resume,
        progress=not args.quiet,
        init=args.init,
        given=given,
    )
    print(f"{args.out}: {json.dumps(metrics)}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train-adapter",
        help="train the VT-Bridge residual adapter on a residual dataset",
        description="Normalisation from the dataset statistics, contact samples weighted up, "
        "validation on held-out episodes, safetensors checkpoints with a JSON config.",
    )
    p.add_argument(
        "residuals",
        nargs="+",
        help="residual datasets made by vtb residuals (several: trained on as one, e.g. "
        "demonstrations plus corrections; same backbone, target, space, horizon and window)",
    )
    p.add_argument("--out", required=True, help="run folder (must not exist unless --resume)")
    p.add_argument(
        "--init",
        help="a finished train-adapter run to start from (its weights, architecture and "
        "normalisation)",
    )
    p.add_argument(
        "--steps",
        type=int,
        default=TrainConfig().steps,
        help="optimiser steps (default about 10 minutes on this CPU)",
    )
    # Defaults are None so that --resume knows which were given (and refuses other values).
    p.add_argument("--batch-size", type=int, help="samples per step (8 per chunk; default 128)")
    p.add_argument("--lr", type=float, help=f"default {TrainConfig().lr}")
    p.add_argument("--contact-weight", type=float, help=f"default {TrainConfig().contact_weight}")
    p.add_argument("--seed", type=int, help="default 0")
    p.add_argument("--device", default="auto", help="auto, cpu, cuda or cuda:N")
    add_processes_flag(p, default=TrainConfig().processes)
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar: a line at each checkpoint instead"
    )
    p.set_defaults(func=_cmd_train)
