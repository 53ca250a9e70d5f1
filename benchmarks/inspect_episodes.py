"""``vtb inspect``'s speed on recordings: its selected read (only the topics the metrics use are
decoded) against the full read (every topic a ``RecordedEpisode`` holds, images aside, decoded
as before the selection), on the same files in the same run; with reading the MCAP records
alone, the floor both share, and that floor through mcap's stock stream reader.

Run: ``uv run python benchmarks/inspect_episodes.py [--episodes N] [--data FOLDER] [--rounds R]``.
Without ``--data`` it first records N scripted pump_bottle episodes (seeds 1000+, the default
camera, as ``vtb record`` does) into a temporary folder. The passes alternate in each round, so
a load that changes during the run weighs on both; the median round is reported, wall and
process CPU time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

from mcap.stream_reader import StreamReader  # noqa: E402

from dataset.quality.inspection import inspect_data, inspect_signals  # noqa: E402
from dataset.quality.recording_signals import from_recording  # noqa: E402
from recorder.mcap_records import MAX_RECORD, read_contents  # noqa: E402
from recorder.reader import EPISODE_TOPICS, episode_files, read_episode  # noqa: E402
from recorder.record import record_episode  # noqa: E402
from teleop.config import TeleopConfig  # noqa: E402
from teleop.session import Episode  # noqa: E402


def _stock_records(files: list[Path]) -> None:
    for path in files:
        with open(path, "rb") as f:
            for _ in StreamReader(f, record_size_limit=MAX_RECORD, validate_crcs=True).records:
                pass


def _passes(folder: Path, files: list[Path]) -> dict[str, Callable[[], object]]:
    return {
        "inspect, full read": lambda: inspect_signals(
            [from_recording(f, EPISODE_TOPICS) for f in files]
        ),
        "inspect, selected read (vtb inspect)": lambda: inspect_data([folder]),
        "MCAP records only (read_contents)": lambda: [read_contents(f) for f in files],
        "MCAP records, mcap's stock StreamReader": lambda: _stock_records(files),
    }


def run(folder: Path, rounds: int) -> None:
    files = episode_files([folder], require=True)
    inspect_data(files[:1])  # imports and the task modules, once a process
    passes = _passes(folder, files)
    wall: dict[str, list[float]] = {name: [] for name in passes}
    cpu: dict[str, list[float]] = {name: [] for name in passes}
    for _ in range(rounds):
        for name, fn in passes.items():
            w, c = time.perf_counter(), time.process_time()
            fn()
            wall[name].append(time.perf_counter() - w)
            cpu[name].append(time.process_time() - c)
    n = len(files)
    size = sum(f.stat().st_size for f in files) / 1e6
    simulated = sum(float(read_episode(f, images=False).time[-1]) for f in files)
    print(f"{n} episodes, {simulated:.0f} s simulated, {size:.1f} MB; median of {rounds} rounds")
    ms = {k: 1000 * statistics.median(v) / n for k, v in wall.items()}
    cpu_ms = {k: 1000 * statistics.median(v) / n for k, v in cpu.items()}
    for name in passes:
        print(f"{name}: {ms[name]:.0f} ms/episode wall, {cpu_ms[name]:.0f} ms CPU")
    full, selected = "inspect, full read", "inspect, selected read (vtb inspect)"
    print(f"ratio full / selected: {ms[full] / ms[selected]:.2f}x wall, ", end="")
    print(f"{cpu_ms[full] / cpu_ms[selected]:.2f}x CPU")
    floor, stock = "MCAP records only (read_contents)", "MCAP records, mcap's stock StreamReader"
    print(f"ratio stock reader / read_contents: {ms[stock] / ms[floor]:.2f}x wall")
    print(f"selected read / MCAP records only: {ms[selected] / ms[floor]:.2f}x wall")
    print(
        f"200 such episodes, projected: {0.2 * ms[selected]:.1f} s selected, "
        f"{0.2 * ms[full]:.1f} s full"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument("--data", type=Path, help="a folder of recordings to inspect instead")
    parser.add_argument("--rounds", type=int, default=5, help="alternating passes over the files")
    args = parser.parse_args()
    if args.data is not None:
        run(args.data, args.rounds)
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for i in range(args.episodes):
            seed = 1000 + i
            with Episode("pump_bottle", seed, TeleopConfig()) as episode:
                record_episode(episode, folder / f"pump_bottle_{seed:06d}.mcap")
        run(folder, args.rounds)


if __name__ == "__main__":
    main()
