"""``vtb recipe``: one collection recipe on one task, through the study's pipeline."""

from __future__ import annotations

import argparse
from pathlib import Path

from core.choices import choice_of
from core.errors import ConfigError, require_output, require_output_folder
from study.demo_budget import require_demo_room
from study.methods.names import MethodName
from study.recipes.out_check import require_outside_recipe_cells
from study.recipes.recipe import RESULTS, DemoRecipe
from study.study_config import StudyConfig
from study.training.backbones.registry import BACKBONE_POLICIES
from teleop.disturbance.spec import allowed
from teleop.tasks.registry import TASKS

RECIPE_METHODS = (MethodName.BACKBONE, MethodName.VT_BRIDGE, MethodName.REFINER)
"""The methods of the recipes' table."""


def _cmd_recipe(args: argparse.Namespace) -> int:
    task = TASKS.create(args.task).name
    recipe = DemoRecipe.parse(args.demos, args.disturb, args.demo_seed)  # a bad SPEC or count
    require_outside_recipe_cells("--out", Path(args.out))
    require_output("--out", args.out, may_exist=True, folder=True)
    study = StudyConfig(
        tasks=(task,),
        demos=recipe.demos,
        trials=args.trials,
        workers=args.workers,
        methods=tuple(args.methods),
        policy=args.policy,
        demo_seed=args.demo_seed,
        init=args.init,
        peft=args.peft,
    )
    require_pool_init(study)
    require_demo_room("--demos", recipe.demos, 1, Path(args.out))
    from dataset.torch_threads import use_torch_threads
    from study.recipes.demo_recipe import run_demo_recipe

    use_torch_threads()
    for path in run_demo_recipe(recipe, task, Path(args.out), study):
        print(f"wrote {path}")
    return 0


def operator_dagger_command(args: argparse.Namespace) -> int:
    """``--labeller operator``: DAgger with the scripted operator labelling in shadow."""
    if args.backbone or args.adapter:
        raise ConfigError(
            "--labeller operator starts from a study folder: give --from, not "
            "--backbone or --adapter"
        )
    if not args.start:
        raise ConfigError(
            "--labeller operator needs --from STUDY/TASK (demos/, backbone/, "
            "the methods' runs: a vtb benchmark or vtb recipe task folder)"
        )
    start = Path(args.start)
    keep = require_output_folder("--keep", args.keep) if args.keep else None
    restorable = keep is not None and (keep / "round_0").is_dir()
    if not start.is_dir() and not restorable:
        raise ConfigError(f"--from {start}: no such folder")
    from study.recipes.operator_dagger import OperatorDagger, Retrain

    cfg = OperatorDagger(
        args.task,
        start,
        args.rounds,
        args.episodes,
        Retrain(args.retrain or Retrain.BOTH),
        max_duration=args.limit,
    )
    out = require_output("--out", args.out, may_exist=True, folder=True)
    from dataset.torch_threads import use_torch_threads
    from study.recipes.operator_dagger import run_operator_dagger
    from study.study_config import StudyConfig

    use_torch_threads()
    study = StudyConfig(tasks=(args.task,), workers=1, methods=RECIPE_METHODS)
    for path in run_operator_dagger(cfg, out, study, keep=keep):
        print(f"wrote {path}")
    return 0


def require_pool_init(study: StudyConfig) -> None:
    """``--init`` a checkpoint of ``--policy`` (JSON only, before any long work)."""
    if study.init is not None:
        from study.training.backbone_init import require_init

        require_init(study.init, study.policy)


def add_pool_arguments(p: argparse.ArgumentParser, defaults: StudyConfig) -> None:
    """``--policy`` (the backbone's lerobot type), ``--init``/``--peft`` (where it starts)
    and ``--demo-seed`` (which pool)."""
    p.add_argument(
        "--policy",
        default=defaults.policy,
        choices=BACKBONE_POLICIES.names(),
        help=f"the backbone's lerobot policy type (default {defaults.policy})",
    )
    p.add_argument(
        "--init",
        metavar="PRETRAINED_DIR",
        help="the backbone starts from this checkpoint of --policy (vtb pretrain-backbone's); "
        "the cell's folder says so (-init, or -lora with --peft)",
    )
    p.add_argument(
        "--peft",
        action="store_true",
        help="with --init: fine-tune LoRA adapters alone (vtb train-backbone --peft)",
    )
    p.add_argument(
        "--demo-seed",
        type=int,
        default=defaults.demo_seed,
        help=f"first demonstration seed (default {defaults.demo_seed}); a second pool of "
        "demonstrations starts elsewhere, e.g. 3000",
    )


def register(sub: argparse._SubParsersAction) -> None:
    defaults = StudyConfig()
    p = sub.add_parser(
        "recipe",
        help="a collection recipe (N demonstrations, plain or disturbed) through the study: "
        "record, export, train, evaluate (resumes)",
        description="Demonstrations are recorded once into OUT/pool/KIND/TASK (seeds 1000 on; "
        "N = 25, 50, 100, 200 share their first episodes), the first N are linked into "
        f"OUT/RECIPE/TASK/demos and the study runs there; OUT/{RESULTS}/TASK/RECIPE_METHOD.json "
        "holds each method's entry with the recipe's name and operator cost, for vtb report. "
        "Every stage is skipped when its output is there.",
    )
    p.add_argument("--task", required=True, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument("--demos", type=int, default=defaults.demos, help="demonstrations (default 50)")
    p.add_argument(
        "--disturb",
        metavar="SPEC[,SPEC...]",
        help=f"disturbed demonstrations, as vtb record --disturb: {allowed()}",
    )
    p.add_argument("--out", required=True, help="recipes folder (resumed if it exists)")
    add_pool_arguments(p, defaults)
    p.add_argument("--trials", type=int, default=defaults.trials)
    p.add_argument("--workers", type=int, default=defaults.workers)
    p.add_argument(
        "--methods",
        nargs="+",
        default=list(RECIPE_METHODS),
        type=choice_of(RECIPE_METHODS, "method"),
        metavar="METHOD",
        help=f"of: {', '.join(RECIPE_METHODS)} (default all)",
    )
    p.set_defaults(func=_cmd_recipe)
