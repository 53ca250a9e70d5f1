"""One training step of the adapter and of the embedded ACT, by precision, thread count and
process count.

For each model it times optimiser steps (forward, backward, clip, step, through the shared
loop ``core.run.train_loop``) on one thread in float32 (the baseline, measured in the same
run), on one thread in bfloat16 (the trainers' default), on two threads in each, and on two
one-thread processes in bfloat16, each taking half of every batch (``core.run.data_parallel``);
it prints steps per second and the ratio against the baseline. Synthetic inputs of the real
shapes (adapter: 16 chunks x 8 steps, 50 x 8 chunks, 50 x 7 force windows; ACT: batch 64,
chunk 50, the joint and scene state), so no data is recorded.

Run: ``uv run python benchmarks/train_step.py [--steps 40] [--rounds 3]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from functools import partial
from typing import Any

import torch

from adapter.batching import Batch
from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter
from adapter.train import weighted_loss
from core.run.data_parallel import Objective
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import Precision
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer
from study.training.train_backbone import POLICY_OBJECTIVE

Case = tuple[torch.nn.Module, Any, Objective]


def adapter_case() -> Case:
    cfg = AdapterConfig(action_dim=8, force_dim=7, horizon=50, window=50)
    model = ResidualAdapter(cfg)
    g, s = 16, 8
    batch = Batch(
        chunks=torch.randn(g, 50, 8),
        group=torch.arange(g).repeat_interleave(s),
        forces=torch.randn(g * s, 50, 7),
        step=torch.randint(0, 50, (g * s,)),
        target=torch.randn(g * s, 8) * 0.1,
        contact=torch.rand(g * s) > 0.5,
    )
    return model, batch, Objective(partial(weighted_loss, contact_weight=5.0))


def act_case() -> Case:
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    cfg = ACTConfig(
        chunk_size=50,
        n_action_steps=50,
        dim_model=128,
        n_heads=4,
        dim_feedforward=512,
        n_encoder_layers=2,
        n_decoder_layers=1,
        use_vae=False,
        pretrained_backbone_weights=None,
        device="cpu",
    )
    cfg.input_features = {
        "observation.state": PolicyFeature(FeatureType.STATE, (8,)),
        "observation.environment_state": PolicyFeature(FeatureType.ENV, (6,)),
    }
    cfg.output_features = {"action": PolicyFeature(FeatureType.ACTION, (8,))}
    policy = ACTPolicy(cfg)
    batch = {
        "observation.state": torch.randn(64, 8),
        "observation.environment_state": torch.randn(64, 6),
        "action": torch.randn(64, 50, 8),
        "action_is_pad": torch.zeros(64, 50, dtype=torch.bool),
    }
    return policy, batch, POLICY_OBJECTIVE


def steps_per_second(
    case: Callable[[], Case], precision: Precision, threads: int, steps: int, processes: int = 1
) -> float:
    """Steps per second after 5 warm-up steps (and the helpers' start) in the same loop."""
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    model, batch, objective = case()
    optimizer = make_optimizer(model.parameters(), 1e-4, 1e-4)
    marks: dict[int, float] = {}

    def after(step: int, loss: float) -> None:
        marks[step] = time.perf_counter()

    settings = LoopSettings(steps + 5, 1.0, precision, progress=False, processes=processes)
    with InterruptGuard() as guard:
        TrainLoop(settings, model, optimizer, guard).run(0, lambda: batch, objective, after)
    return steps / (marks[steps + 5] - marks[5])


SETTINGS = (
    (1, 1, Precision.FLOAT32),  # the baseline
    (1, 1, Precision.BFLOAT16),
    (1, 2, Precision.FLOAT32),
    (1, 2, Precision.BFLOAT16),
    (2, 1, Precision.BFLOAT16),
)
"""(processes, threads, precision) of each row."""


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=40, help="timed steps a setting a round")
    parser.add_argument(
        "--rounds",
        type=int,
        default=3,
        help="rounds over every setting in turn; each row is its median (the machine's speed "
        "drifts over minutes, so the settings are interleaved, not run one after the other)",
    )
    args = parser.parse_args(argv)
    print("| model | processes x threads | precision | steps/s | against 1 thread, float32 |")
    print("| --- | --- | --- | --- | --- |")
    for name, case in (("adapter", adapter_case), ("ACT", act_case)):
        rates: dict[int, list[float]] = {i: [] for i in range(len(SETTINGS))}
        for _ in range(args.rounds):
            for i, (processes, threads, precision) in enumerate(SETTINGS):
                rates[i].append(steps_per_second(case, precision, threads, args.steps, processes))
        base = statistics.median(rates[0])
        for i, (processes, threads, precision) in enumerate(SETTINGS):
            rate = statistics.median(rates[i])
            print(
                f"| {name} | {processes} x {threads} | {precision.value} | {rate:.1f} "
                f"| {rate / base:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
