"""Multi-task pretraining's cost (``vtb pretrain-backbone``) against one task's training.

Trains SmolVLA at its default size (batch 64, bfloat16, the command's thread setting) for
``--steps`` steps twice: on the first export alone (the baseline, ``vtb train-backbone``'s
path) and on every export given at once (the pretraining's), and prints for each the seconds
spent before the first step (opening the exports, building the policy, decoding every camera
frame once), the steps per second after it, and the ratio of the pretraining's rate to the
baseline's. Then it projects a pretraining on ``--project-demos`` demonstrations a task for
four tasks: the decoding scaled by frames, the steps at the measured rate.

The split between setup and steps is where the last camera finishes decoding (the training's
own log line), so no step is timed with the decoding in it. The machine's other load is not
controlled: run it on an idle machine for figures to quote, or say what else ran.

Run: ``uv run python benchmarks/pretrain_speed.py EXPORT [EXPORT ...] [--steps 40]``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from dataset.torch_threads import use_torch_threads
from study.training.backbone_train_config import BackboneTrainConfig
from study.training.pretrain_backbone import PRETRAIN_STEPS
from study.training.train_backbone import train_on_exports


def timed_training(roots: list[Path], steps: int, out: Path) -> tuple[float, float, int]:
    """(setup s, steps per s, frames) of one training of ``steps`` steps on ``roots``."""
    marks: list[float] = []

    def log(line: str) -> None:
        if "decoded once" in line:
            marks.append(time.perf_counter())

    start = time.perf_counter()
    cfg = BackboneTrainConfig(policy="smolvla", steps=steps)
    train_on_exports(roots, out, cfg, progress=False, log=log)
    end = time.perf_counter()
    frames = sum(json.loads((r / "meta/info.json").read_text())["total_frames"] for r in roots)
    return marks[-1] - start, steps / (end - marks[-1]), frames


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("roots", nargs="+", type=Path, metavar="EXPORT")
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--project-demos", type=int, default=200)
    parser.add_argument("--frames-per-demo", type=float, default=341.0, help="the pump's mean")
    args = parser.parse_args(argv)
    use_torch_threads()
    with tempfile.TemporaryDirectory() as tmp:
        base = timed_training(args.roots[:1], args.steps, Path(tmp) / "one")
        multi = timed_training(args.roots, args.steps, Path(tmp) / "all")
    print("| training | exports | frames | setup s | steps/s | against one task |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, (setup, rate, frames), n in (
        ("one task", base, 1),
        ("pretraining", multi, len(args.roots)),
    ):
        print(f"| {name} | {n} | {frames} | {setup:.1f} | {rate:.2f} | {rate / base[1]:.2f} |")
    setup, rate, frames = multi
    total = 4 * args.project_demos * args.frames_per_demo
    decode = setup * total / frames  # the decoding dominates the setup once the data is large
    hours = (decode + PRETRAIN_STEPS / rate) / 3600
    print(
        f"projected for 4 tasks x {args.project_demos} demos ({total:.0f} frames): decoding "
        f"about {decode / 60:.0f} min, {PRETRAIN_STEPS} steps {PRETRAIN_STEPS / rate / 3600:.2f} "
        f"h, in all {hours:.2f} h"
    )


if __name__ == "__main__":
    main()
