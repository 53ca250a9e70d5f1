"""Export throughput: frames per second (both cameras) of ``vtb export``, against lerobot's
own writer fed the same frames already decoded (no conversion), measured in the same run.

Run: ``uv run python benchmarks/export_speed.py [--episodes N]``. It records N pump_bottle
episodes at 224x224 into a temporary folder first.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

from dataset.export import export  # noqa: E402
from dataset.features import (  # noqa: E402
    CAMERAS,
    FPS,
    ROBOT_TYPE,
    decode_jpeg,
    episode_frames,
    image_key,
    lerobot_features,
)
from recorder.reader import read_episode  # noqa: E402
from recorder.record import record_episode  # noqa: E402
from teleop.session import Episode  # noqa: E402


def writer_only(frames: list[list[dict]], root: Path, size: tuple[int, int]) -> float:
    from lerobot.configs.video import RGBEncoderConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    start = time.perf_counter()
    ds = LeRobotDataset.create(
        "local/bench",
        FPS,
        lerobot_features(*size),
        root=root,
        robot_type=ROBOT_TYPE,
        use_videos=True,
        video_backend="pyav",
        rgb_encoder=RGBEncoderConfig(vcodec="h264"),
    )
    for episode in frames:
        for frame in episode:
            ds.add_frame(dict(frame))
        ds.save_episode()
    ds.finalize()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths = []
        for seed in range(args.episodes):
            path = folder / "mcap" / f"pump_bottle_{seed:06d}.mcap"
            path.parent.mkdir(exist_ok=True)
            with Episode("pump_bottle", seed) as episode:
                record_episode(episode, path)
            paths.append(path)
        decoded = []
        for path in paths:
            ep = read_episode(path)
            values = episode_frames(ep)
            frames = []
            for i in range(len(ep)):
                frame = values.frame(i)
                for cam in CAMERAS:
                    frame[image_key(cam)] = decode_jpeg(ep.images[cam][i])
                frame["task"] = values.task
                frames.append(frame)
            decoded.append(frames)
        n = sum(len(f) for f in decoded)
        size = decoded[0][0][image_key("left")].shape[:2]
        # Warm up lerobot, PyAV and the encoder once, so neither measurement pays for imports.
        writer_only([decoded[0][:30]], folder / "warmup", size)
        start = time.perf_counter()
        export(paths, folder / "exported", log=lambda line: None, progress=False)
        full = time.perf_counter() - start
        base = writer_only(decoded, folder / "baseline", size)
        print(f"{n} frames, 2 cameras at {size[1]}x{size[0]}, h264")
        print(f"vtb export: {n / full:.1f} frames/s ({full:.2f} s)")
        print(
            f"lerobot writer alone: {n / base:.1f} frames/s ({base:.2f} s); "
            f"export / writer time {full / base:.2f}"
        )


if __name__ == "__main__":
    main()
