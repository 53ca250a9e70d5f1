"""``vtb tasks``: list the tasks with where each comes from, write a new one, check one."""

from __future__ import annotations

import argparse
import sys
import time
from enum import StrEnum
from pathlib import Path

from core.errors import ConfigError, PluginError
from teleop.taskdev.check_report import CheckConfig
from teleop.tasks.registry import TASKS

# The check's episodes (MuJoCo, the numba kernels) load inside the command: the parser does not.


class Action(StrEnum):
    LIST = "list"
    NEW = "new"
    CHECK = "check"


def _problem(text: str) -> None:
    print(f"vtb tasks: error: {text}", file=sys.stderr)


def _list(args: argparse.Namespace) -> int:
    if args.name is not None:
        raise ConfigError(f"vtb tasks list takes no name, got {args.name!r}")
    broken, listed = 0, set()
    for name in TASKS.names():
        source = TASKS.source(name).describe()
        try:
            task = TASKS.create(name)
        except PluginError as exc:
            broken += 1
            _problem(str(exc))
            continue
        listed.add(name)
        print(f"{name}: {task.instruction} [{source}]")
    for problem in TASKS.problems():
        if problem.name in listed:  # a built-in kept its name over a plugin's
            broken += 1
            _problem(problem.message)
    return 1 if broken else 0


def _new(args: argparse.Namespace) -> int:
    from teleop.taskdev.scaffold import NewTask, write_task_package

    if args.name is None or args.out is None:
        raise ConfigError("vtb tasks new needs a NAME and --out DIR (the package's new folder)")
    out = Path(args.out)
    written = write_task_package(args.name, out, TASKS.names())
    new = NewTask(args.name)
    print(f"wrote {len(written)} files to {out}: {', '.join(str(p) for p in written)}")
    print(
        f"next: uv pip install -e {out}; vtb tasks check {args.name} "
        f"(not installed: cd {out} && vtb tasks check {new.module}.task:{new.class_name})"
    )
    return 0


def _check(args: argparse.Namespace) -> int:
    config = CheckConfig(seeds=args.seeds, first_seed=args.seed)
    names = [TASKS.require(args.name)] if args.name is not None else TASKS.names()
    for name in names:
        TASKS.create(name)  # every task loads before any episode runs
    from teleop.taskdev.conformance import check_task

    failed = []
    for name in names:
        start = time.perf_counter()
        print(f"{name}: checking on seeds {config.first_seed}-{config.seed_list[-1]}", flush=True)
        report = check_task(
            lambda n=name: TASKS.create(n),
            config,
            on_finding=lambda f, n=name: print(f"  {n}: {f.line()}", flush=True),
        )
        wall = time.perf_counter() - start
        verdict = "passed" if report.passed else f"FAILED {len(report.failures)} finding(s)"
        print(f"{name}: {verdict} in {wall:.1f} s", flush=True)
        if not report.passed:
            failed.append(name)
    if failed:
        _problem(f"{len(failed)} task(s) failed the check: {', '.join(failed)}")
        return 1
    return 0


def _cmd_tasks(args: argparse.Namespace) -> int:
    return {Action.LIST: _list, Action.NEW: _new, Action.CHECK: _check}[Action(args.action)](args)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vtb tasks`` to the ``vtb`` parser."""
    defaults = CheckConfig()
    p = sub.add_parser(
        "tasks",
        help="list the tasks and where each comes from; 'new' writes a task package, "
        "'check' runs the conformance check",
        description=(
            "vtb tasks [list]: every task, built-in, from an installed package (entry-point "
            "group vtb.tasks) or broken (one line each, exit 1). vtb tasks new NAME --out DIR: "
            "an installable package with a template task. vtb tasks check [NAME]: the "
            "conformance check of one task (a name or package.module:Class), or of every "
            "registered task; exit 1 when a property fails."
        ),
    )
    p.add_argument(
        "action",
        nargs="?",
        default=Action.LIST.value,
        choices=[a.value for a in Action],
        metavar="ACTION",
        help="list (the default), new or check",
    )
    p.add_argument(
        "name",
        nargs="?",
        metavar="NAME",
        help="new: the new task's name; check: a task or package.module:Class (default: all)",
    )
    p.add_argument("--out", help="new: the package's folder (must not exist)")
    p.add_argument(
        "--seeds",
        type=int,
        default=defaults.seeds,
        help=f"check: seeds to run (default {defaults.seeds}, about 10 s a task; the replay "
        f"property needs at least {defaults.min_replays + 1})",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=defaults.first_seed,
        help=f"check: the first seed (default {defaults.first_seed})",
    )
    p.set_defaults(func=_cmd_tasks)
