"""``vtb inspect``'s speed: wall seconds to inspect a folder of recordings, against reading
the same recordings' MCAP messages only (no CDR decoding, no alignment) and against the reader
without images, measured in the same run.

Run: ``uv run python benchmarks/inspect_episodes.py [--episodes N] [--data FOLDER]``. Without
``--data`` it first records N scripted pump_bottle episodes (seeds 1000+, the default camera)
into a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

from dataset.quality.inspection import inspect_data  # noqa: E402
from recorder.mcap_records import read_contents  # noqa: E402
from recorder.reader import episode_files, read_episode  # noqa: E402
from recorder.record import record_episode  # noqa: E402
from teleop.config import TeleopConfig  # noqa: E402
from teleop.session import Episode  # noqa: E402


def _timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def run(folder: Path) -> None:
    files = episode_files([folder], require=True)
    inspect_data(files[:1])  # imports and the task modules, once a process
    messages = _timed(lambda: [read_contents(f) for f in files])
    reader = _timed(lambda: [read_episode(f, images=False) for f in files])
    inspect = _timed(lambda: inspect_data([folder]))
    n = len(files)
    size = sum(f.stat().st_size for f in files) / 1e6
    simulated = sum(float(read_episode(f, images=False).time[-1]) for f in files)
    print(f"{n} episodes, {simulated:.0f} s simulated, {size:.1f} MB")
    print(f"messages only (read_contents): {messages:.2f} s ({1000 * messages / n:.0f} ms/episode)")
    print(f"reader, images=False: {reader:.2f} s ({1000 * reader / n:.0f} ms/episode)")
    print(f"vtb inspect: {inspect:.2f} s ({1000 * inspect / n:.0f} ms/episode)")
    print(f"ratio inspect / messages only: {inspect / messages:.2f}x")
    print(f"ratio inspect / reader: {inspect / reader:.2f}x")
    print(f"200 such episodes, extrapolated: {200 * inspect / n:.1f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument("--data", type=Path, help="a folder of recordings to inspect instead")
    args = parser.parse_args()
    if args.data is not None:
        run(args.data)
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for i in range(args.episodes):
            seed = 1000 + i
            with Episode("pump_bottle", seed, TeleopConfig()) as episode:
                record_episode(episode, folder / f"pump_bottle_{seed:06d}.mcap")
        run(folder)


if __name__ == "__main__":
    main()
