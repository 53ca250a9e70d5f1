"""One recipe cell end to end, stage by stage, against its demonstrations' seconds.

Records N demonstrations (plain, or disturbed with ``--disturb``), exports them, trains the
embedded backbone, builds the residuals, trains the adapter and the refiner, and evaluates
the backbone, VT-Bridge and the refiner, through the study's own stages (``study.benchmark``),
in a fresh folder. For each stage it prints the wall time and the CPU time (this process and
its children), and the whole cell's wall time against the operator's seconds behind the
demonstrations: the issue's ratio (aim: 1.5). For the backbone and the adapter trainings it
prints the FLOP rate achieved (FLOP of one step counted by ``torch.utils.flop_counter``,
times the steps, over the training's own wall time) against the machine's own limit measured
in the same run: a matmul of the same size class on one thread, times the training's
processes (``core.run.data_parallel``: one thread each).

Run: ``uv run python benchmarks/recipe_cell.py --task pump_bottle --demos 6``; the defaults are
a small cell of a few minutes; ``--demos 50 --backbone-steps 6000 --adapter-steps 10000
--refiner-steps 3000 --trials 20`` is the studio's cell. The script uses only the study's
stage functions, so the same file times an older checkout too (``PYTHONPATH=OLD``).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

import torch  # noqa: E402

from dataset.residuals.store import ResidualDataset  # noqa: E402
from recorder.record import record_many  # noqa: E402
from study.benchmark import (  # noqa: E402
    TaskStudy,
    build_the_residuals,
    evaluate_the_methods,
    train_the_backbone,
    train_the_methods,
)
from study.recipes.cost import recording_cost  # noqa: E402
from study.seeds import DEMO_SEED  # noqa: E402
from study.study_config import StudyConfig  # noqa: E402
from teleop.config import TeleopConfig  # noqa: E402
from teleop.disturbance.spec import parse_disturb  # noqa: E402


def cpu_seconds() -> float:
    """User and system CPU of this process and its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


class Stages:
    def __init__(self) -> None:
        self.rows: list[tuple[str, float, float]] = []

    def run(self, name: str, fn, *args):
        wall, cpu = time.perf_counter(), cpu_seconds()
        result = fn(*args)
        self.rows.append((name, time.perf_counter() - wall, cpu_seconds() - cpu))
        print(f"  {name}: {self.rows[-1][1]:.1f} s", flush=True)
        return result


def run_wall(run: Path, steps: int, fallback: float) -> float:
    """A training run's own wall time (it may share its stage with another), from the times
    of its first and last checkpoints scaled to all its steps; ``fallback`` if it kept one."""
    kept = sorted((run / "checkpoints").glob("step_*"))
    if len(kept) < 2:
        return fallback
    first, last = (p / "model.safetensors" for p in (kept[0], kept[-1]))
    done = int(kept[-1].name.split("_")[1]) - int(kept[0].name.split("_")[1])
    return (last.stat().st_mtime - first.stat().st_mtime) * steps / done


def adapter_flop(run: Path, residuals: Path) -> float:
    """FLOP of one training step (forward and backward) of the adapter run's model."""
    from torch.utils.flop_counter import FlopCounterMode

    from adapter.batching import ChunkBatcher
    from adapter.checkpoint import load_adapter
    from adapter.train import weighted_loss

    config = json.loads((run / "config.json").read_text())["train"]
    model = load_adapter(run).train()
    batch = ChunkBatcher(
        ResidualDataset(residuals), config["chunks_per_batch"], config["steps_per_chunk"], 0
    ).sample()
    with FlopCounterMode(display=False) as counter:
        weighted_loss(model, batch, 5.0).backward()
    return counter.get_total_flops()


def backbone_flop(folder: Path, lerobot: Path, task: str) -> float:
    """FLOP of one training step (forward and backward) of the embedded backbone."""
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.factory import make_pre_post_processors
    from torch.utils.flop_counter import FlopCounterMode

    from dataset.lerobot_root import open_dataset
    from study.training.backbones.registry import BACKBONE_POLICIES

    summary = json.loads((folder / "vtb_backbone.json").read_text())
    policy = ACTPolicy.from_pretrained(folder).train()
    ds = open_dataset(lerobot, f"local/{task}")
    pre, _ = make_pre_post_processors(policy.config, dataset_stats=ds.meta.stats)
    data = BACKBONE_POLICIES.create("act").samples(ds, policy.config, False, lambda line: None)
    loader = torch.utils.data.DataLoader(data, batch_size=summary["train"]["batch_size"])
    with FlopCounterMode(display=False) as counter:
        policy.forward(pre(next(iter(loader))))[0].backward()
    return counter.get_total_flops()


def matmul_rate(rows: int, inner: int = 128, cols: int = 512, repeat: int = 200) -> float:
    """FLOP/s of (rows x inner) @ (inner x cols) on this process's torch threads."""
    a, b = torch.randn(rows, inner), torch.randn(inner, cols)
    for _ in range(10):
        a @ b
    start = time.perf_counter()
    for _ in range(repeat):
        a @ b
    return 2 * rows * inner * cols * repeat / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="pump_bottle")
    parser.add_argument("--demos", type=int, default=6)
    parser.add_argument("--disturb", default=None, help="as vtb record --disturb")
    parser.add_argument("--backbone-steps", type=int, default=300)
    parser.add_argument("--adapter-steps", type=int, default=500)
    parser.add_argument("--refiner-steps", type=int, default=150)
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None, help="cell folder (default: a temp)")
    args = parser.parse_args(argv)
    cfg = StudyConfig(
        tasks=(args.task,),
        demos=args.demos,
        trials=args.trials,
        backbone_steps=args.backbone_steps,
        adapter_steps=args.adapter_steps,
        refiner_steps=args.refiner_steps,
        workers=args.workers,
        methods=("backbone", "vt-bridge", "vla-touch-refiner"),
    )
    disturb = parse_disturb(args.disturb) if args.disturb else ()
    with tempfile.TemporaryDirectory() as tmp:
        base = (args.out or Path(tmp)) / args.task
        if base.exists():
            parser.error(f"--out {args.out}: {base} exists")
        study = TaskStudy(args.task, base, cfg, lambda line: None, None)
        stages = Stages()
        demos = base / "demos"
        stages.run(
            "record",
            lambda: record_many(
                args.task,
                args.demos,
                demos,
                DEMO_SEED,
                args.workers,
                TeleopConfig(),
                lambda s: None,
                lambda dt: None,
                disturb=disturb,
            ),
        )
        from dataset.export import export

        stages.run(
            "export",
            lambda: export([demos], study.lerobot, repo_id=f"local/{args.task}", progress=False),
        )
        backbone = stages.run("train-backbone", train_the_backbone, study)
        stages.run("residuals", build_the_residuals, study, backbone)
        import study.benchmark as stages_of

        schedule = getattr(stages_of, "train_and_evaluate", None)  # absent before it existed
        if schedule is not None:  # the trainings and the trials as one schedule
            stages.run(
                "train-adapter and refiner, and the trials",
                lambda: schedule(study) or train_the_methods(study),
            )
            stages.run("eval (read back)", evaluate_the_methods, study, backbone, [])
        else:
            stages.run("train-adapter and refiner", train_the_methods, study)
            stages.run("eval", evaluate_the_methods, study, backbone, [])
        seconds = recording_cost([demos]).demo_seconds
        report(args, stages, seconds, base)


def report(args, stages: Stages, seconds: float, base: Path) -> None:
    total = sum(wall for _, wall, _ in stages.rows)
    print(
        f"\n{args.task}, {args.demos} demos ({seconds:.0f} s of demonstrations), steps "
        f"{args.backbone_steps} / {args.adapter_steps} / {args.refiner_steps}, "
        f"{args.trials} trials a method, torch {torch.__version__}"
    )
    print("| stage | wall s | CPU s | CPU / wall |\n| --- | --- | --- | --- |")
    for name, wall, cpu in stages.rows:
        print(f"| {name} | {wall:.1f} | {cpu:.1f} | {cpu / max(wall, 1e-9):.2f} |")
    print(f"| whole cell | {total:.1f} | {sum(c for *_, c in stages.rows):.1f} | |")
    print(f"whole cell / demonstrations' seconds: {total / seconds:.2f} (aim: 1.5)")

    def wall_of(stage: str) -> float:
        return next(wall for name, wall, _ in stages.rows if name == stage)

    threads = 1  # the trainings' thread count (dataset.torch_threads.TRAIN_THREADS)
    torch.set_num_threads(threads)
    adapter = base / "adapter_desired"
    rates = [
        (
            "train-backbone",
            64 * 50,
            backbone_flop(base / "backbone", base / "lerobot", args.task) * args.backbone_steps,
            wall_of("train-backbone"),
            base / "backbone" / "vtb_backbone.json",
        ),
        (
            "train-adapter",
            128 * 11,
            adapter_flop(adapter, base / "residuals_desired") * args.adapter_steps,
            run_wall(adapter, args.adapter_steps, stages.rows[4][1]),
            adapter / "config.json",
        ),
    ]
    print(
        "\n| training | cores | GFLOP/s achieved | matmul GFLOP/s (same size class, "
        f"{threads} thread) | achieved / (matmul x cores) |\n| --- | --- | --- | --- | --- |"
    )
    for name, rows, flop, wall, settings in rates:
        cores = _processes(settings)
        achieved, limit = flop / wall, matmul_rate(rows)
        print(
            f"| {name} | {cores} | {achieved / 1e9:.1f} | {limit / 1e9:.1f} "
            f"| {achieved / limit / cores:.2f} |"
        )


def _processes(settings: Path) -> int:
    """The processes a training ran on (its stored ``train.processes``; one before it was
    kept), each on one thread."""
    return int(json.loads(settings.read_text())["train"].get("processes", 1))


if __name__ == "__main__":
    main()
