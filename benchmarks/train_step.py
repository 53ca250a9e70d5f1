"""One training step of the adapter and of the embedded ACT, by precision and thread count.

For each model it times optimiser steps (forward, backward, clip, step, through the shared
loop ``core.run.train_loop``) on one thread in float32 (the baseline, measured in the same
run), on one thread in bfloat16 (the trainers' default), and on two threads in each, and
prints steps per second and the ratio against the baseline. Synthetic inputs of the real
shapes (adapter: 16 chunks x 8 steps, 50 x 8 chunks, 50 x 7 force windows; ACT: batch 64,
chunk 50, the joint and scene state), so no data is recorded.

Run: ``uv run python benchmarks/train_step.py [--steps 40]``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import torch

from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter
from core.run.data_parallel import Objective
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import Precision
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer


def adapter_case() -> tuple[torch.nn.Module, Callable[[], torch.Tensor]]:
    cfg = AdapterConfig(action_dim=8, force_dim=7, horizon=50, window=50)
    model = ResidualAdapter(cfg)
    g, s = 16, 8
    chunks, forces = torch.randn(g, 50, 8), torch.randn(g * s, 50, 7)
    group, step = torch.arange(g).repeat_interleave(s), torch.randint(0, 50, (g * s,))
    target = torch.randn(g * s, 8) * 0.1

    def loss() -> torch.Tensor:
        return ((model(chunks, group, forces, step) - target) ** 2).mean()

    return model, loss


def act_case() -> tuple[torch.nn.Module, Callable[[], torch.Tensor]]:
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

    def loss() -> torch.Tensor:
        return policy.forward(batch)[0]

    return policy, loss


def steps_per_second(case, precision: Precision, threads: int, steps: int) -> float:
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    model, loss = case()
    optimizer = make_optimizer(model.parameters(), 1e-4, 1e-4)
    with InterruptGuard() as guard:
        objective = Objective(lambda m, batch: loss())
        TrainLoop(LoopSettings(5, 1.0, precision, progress=False), model, optimizer, guard).run(
            0, lambda: None, objective
        )
        loop = TrainLoop(
            LoopSettings(steps, 1.0, precision, progress=False), model, optimizer, guard
        )
        start = time.perf_counter()
        loop.run(0, lambda: None, objective)
    return steps / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=40)
    args = parser.parse_args(argv)
    print("| model | threads | precision | steps/s | against 1 thread, float32 |")
    print("| --- | --- | --- | --- | --- |")
    for name, case in (("adapter", adapter_case), ("ACT", act_case)):
        base = steps_per_second(case, Precision.FLOAT32, 1, args.steps)
        print(f"| {name} | 1 | float32 | {base:.1f} | 1.00 |", flush=True)
        for threads, precision in (
            (1, Precision.BFLOAT16),
            (2, Precision.FLOAT32),
            (2, Precision.BFLOAT16),
        ):
            rate = steps_per_second(case, precision, threads, args.steps)
            print(
                f"| {name} | {threads} | {precision.value} | {rate:.1f} | {rate / base:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
