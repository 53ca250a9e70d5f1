"""Adapter speed: parameter count; per-chunk encoding and per-step residual latency at batch 1
on 1 and 2 CPU threads, eager (inference mode) and TorchScript (traced, frozen), against the
paper's 0.4 ms (encoding) and 0.7 ms (residual) on an RTX 3090 and against the same adapter
with one force token per reading (the baseline, measured in the same run); training
throughput.

Run: ``uv run python benchmarks/adapter_speed.py``.
"""

from __future__ import annotations

import time

import torch

from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter, parameter_count

PAPER_ENCODE_MS, PAPER_RESIDUAL_MS = 0.4, 0.7


def _time(fn, repeats: int = 300) -> float:
    for _ in range(20):
        fn()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - start) / repeats * 1e3


class _Encode(torch.nn.Module):
    def __init__(self, m: ResidualAdapter) -> None:
        super().__init__()
        self.m = m

    def forward(self, chunk: torch.Tensor) -> torch.Tensor:
        return self.m.encode_chunk(chunk)


class _Residual(torch.nn.Module):
    def __init__(self, m: ResidualAdapter) -> None:
        super().__init__()
        self.m = m

    def forward(self, z, forces, step, action):
        return self.m.residual(z, forces, step, action)


def _latencies(cfg: AdapterConfig) -> dict[tuple[int, str], tuple[float, float]]:
    """(threads, path) -> (encode ms, residual ms) at batch 1."""
    model = ResidualAdapter(cfg).eval()
    chunk = torch.randn(1, cfg.horizon, cfg.action_dim)
    forces = torch.randn(1, cfg.window, cfg.force_dim)
    step = torch.tensor([7])
    with torch.inference_mode():
        z = model.encode_chunk(chunk)
        action = chunk[:, 7]
    with torch.no_grad():
        encode_ts = torch.jit.freeze(torch.jit.trace(_Encode(model).eval(), (chunk,)))
        residual_ts = torch.jit.freeze(
            torch.jit.trace(_Residual(model).eval(), (z, forces, step, action))
        )
    out = {}
    for threads in (1, 2):
        torch.set_num_threads(threads)
        with torch.inference_mode():
            out[threads, "eager"] = (
                _time(lambda: model.encode_chunk(chunk)),
                _time(lambda: model.residual(z, forces, step, action)),
            )
        with torch.no_grad():
            out[threads, "torchscript"] = (
                _time(lambda: encode_ts(chunk)),
                _time(lambda: residual_ts(z, forces, step, action)),
            )
    return out


def main() -> None:
    cfg = AdapterConfig()
    per_reading = AdapterConfig(force_patch=1)
    print(
        f"parameters: {parameter_count(ResidualAdapter(cfg)):,} (paper: 0.98M); "
        f"one token per force reading: {parameter_count(ResidualAdapter(per_reading)):,}"
    )
    base, fast = _latencies(per_reading), _latencies(cfg)
    print(
        f"{'threads':>7} {'path':>12} {'encode ms':>10} {'residual ms':>12} "
        f"{'vs paper enc':>13} {'vs paper res':>13} {'res, 1 token/reading':>21} {'ratio':>6}"
    )
    for key, (enc, res) in fast.items():
        threads, path = key
        print(
            f"{threads:>7} {path:>12} {enc:10.3f} {res:12.3f} {enc / PAPER_ENCODE_MS:13.2f} "
            f"{res / PAPER_RESIDUAL_MS:13.2f} {base[key][1]:21.3f} {res / base[key][1]:6.2f}"
        )
    torch.set_num_threads(2)
    train_model = ResidualAdapter(cfg).train()
    opt = torch.optim.AdamW(train_model.parameters(), lr=3e-4)
    g, s = 16, 8
    chunks = torch.randn(g, cfg.horizon, cfg.action_dim)
    group = torch.arange(g).repeat_interleave(s)
    f = torch.randn(g * s, cfg.window, cfg.force_dim)
    k = torch.randint(0, cfg.horizon, (g * s,))
    target = torch.randn(g * s, cfg.action_dim) * 0.01

    def train_step() -> None:
        loss = ((train_model(chunks, group, f, k) - target) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()

    ms = _time(train_step, repeats=20)

    def per_sample() -> torch.Tensor:
        return (train_model(chunks[group], torch.arange(g * s), f, k) - target) ** 2

    ungrouped = _time(lambda: (per_sample().mean().backward(), opt.zero_grad()), repeats=10)
    print(
        f"training: {g * s / ms * 1e3:.0f} samples/s with {g} chunks x {s} steps per batch; "
        f"encoding every sample's chunk instead: {g * s / ungrouped * 1e3:.0f} samples/s "
        f"({ungrouped / ms:.2f}x slower)"
    )


if __name__ == "__main__":
    main()
