"""Residual building: samples per second of ``build_residuals`` with the ``hold`` backbone,
against the floor of the same run: reading the dataset's columns and calling the backbone
on every chunk start, without aligning, computing or storing targets.

Run: ``uv run python benchmarks/residual_speed.py [--episodes N]``. It records and exports N
pump_bottle episodes (64x48 cameras) into a temporary folder first.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

from dataset.backbones.hold import HoldBackbone  # noqa: E402
from dataset.export import export  # noqa: E402
from dataset.features import STATE  # noqa: E402
from dataset.residuals.build import build_residuals  # noqa: E402
from dataset.residuals.config import ResidualConfig  # noqa: E402
from recorder.record import record_episode  # noqa: E402
from teleop.config import CameraConfig, TeleopConfig  # noqa: E402
from teleop.session import Episode  # noqa: E402


def floor(root: Path, backbone: HoldBackbone) -> float:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    start = time.perf_counter()
    ds = LeRobotDataset("local/vtb", root=root, video_backend="pyav")
    states = ds.hf_dataset.with_format("numpy")[STATE]
    for state in states:
        backbone.predict_chunk({STATE: state})
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=3)
    args = parser.parse_args()
    config = TeleopConfig(camera=CameraConfig(width=64, height=48))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "mcap").mkdir()
        for seed in range(args.episodes):
            with Episode("pump_bottle", seed, config) as episode:
                record_episode(episode, folder / "mcap" / f"pump_bottle_{seed:06d}.mcap")
        root = folder / "root"
        export([folder / "mcap"], root, log=lambda line: None, progress=False)
        backbone = HoldBackbone(50)
        base = floor(root, backbone)  # also warms up lerobot's imports for the next call
        base = floor(root, backbone)
        start = time.perf_counter()
        manifest = build_residuals(
            root, backbone, folder / "res", ResidualConfig(), progress=False, log=lambda line: None
        )
        full = time.perf_counter() - start
        samples = manifest["counts"]["samples"]
        stored = sum(p.stat().st_size for p in (folder / "res").rglob("*") if p.is_file())
        windows = samples * 50 * 7 * 4  # what materialising every float32 force window takes
        print(f"{samples} samples from {manifest['counts']['chunks']} chunks")
        print(f"build_residuals: {samples / full:.0f} samples/s ({full:.2f} s)")
        print(f"floor (read + backbone only): {base:.2f} s; build / floor {full / base:.2f}")
        print(
            f"stored {stored / 1e6:.1f} MB; materialised windows alone would be "
            f"{windows / 1e6:.1f} MB ({windows / stored:.0f}x)"
        )


if __name__ == "__main__":
    main()
