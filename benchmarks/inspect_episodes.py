"""``vtb inspect``'s speed on recordings: its selected read (only the topics the metrics use are
decoded) against the full read (every topic a ``RecordedEpisode`` holds, images aside), on the
same files in the same run; and each of the read's two other levers against the read without
it: the garbage collector paused while a file is read, and mcap's message index records left
unparsed. "before" is the full read without either lever, what inspect did before all three
(it converted every topic to arrays too, so it understates that a little).

Run: ``uv run python benchmarks/inspect_episodes.py [--episodes N] [--data FOLDER] [--rounds R]``.
Without ``--data`` it first records N scripted pump_bottle episodes (seeds 1000+, the default
camera, as ``vtb record`` does) into a temporary folder. The passes alternate in each round, so
a load that changes during the run weighs on all; the median round is reported, wall and
process CPU time.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

from mcap.stream_reader import StreamReader  # noqa: E402

import recorder.aligned_channels  # noqa: E402
import recorder.mcap_records  # noqa: E402
from core.gc_pause import gc_paused  # noqa: E402
from dataset.quality.inspection import inspect_data, inspect_signals  # noqa: E402
from dataset.quality.recording_signals import from_recording  # noqa: E402
from recorder.mcap_records import read_contents  # noqa: E402
from recorder.reader import EPISODE_TOPICS, episode_files, read_episode  # noqa: E402
from recorder.record import record_episode  # noqa: E402
from teleop.config import TeleopConfig  # noqa: E402
from teleop.session import Episode  # noqa: E402


@contextlib.contextmanager
def _without(gc_pause: bool = False, index_skip: bool = False):
    """The read with a lever taken out: the collector left running, or mcap's own reader."""
    saved = recorder.aligned_channels.gc_paused, recorder.mcap_records._Reader
    if gc_pause:
        recorder.aligned_channels.gc_paused = contextlib.nullcontext
    if index_skip:
        recorder.mcap_records._Reader = StreamReader
    try:
        yield
    finally:
        recorder.aligned_channels.gc_paused, recorder.mcap_records._Reader = saved


FULL, SELECTED = "full read", "selected read (vtb inspect)"
BEFORE, GC_ON, STOCK = "before", "selected read, collector running", "selected, stock mcap reader"
RECORDS = "MCAP records only (read_contents, the collector paused)"


def _passes(folder: Path, files: list[Path]) -> dict[str, Callable[[], object]]:
    def full() -> object:
        return inspect_signals([from_recording(f, EPISODE_TOPICS) for f in files])

    def selected() -> object:
        return inspect_data([folder])

    def before() -> object:
        with _without(gc_pause=True, index_skip=True):
            return full()

    def gc_on() -> object:
        with _without(gc_pause=True):
            return selected()

    def stock() -> object:
        with _without(index_skip=True):
            return selected()

    def records() -> object:
        with gc_paused():
            return [read_contents(f) for f in files]

    return {
        BEFORE: before,
        FULL: full,
        SELECTED: selected,
        GC_ON: gc_on,
        STOCK: stock,
        RECORDS: records,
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
    for name, base in (
        (BEFORE, "all three levers"),
        (FULL, "the selection"),
        (GC_ON, "the collector paused"),
        (STOCK, "message indexes skipped"),
    ):
        print(
            f"{base} ({name} / selected): {ms[name] / ms[SELECTED]:.2f}x wall, "
            f"{cpu_ms[name] / cpu_ms[SELECTED]:.2f}x CPU"
        )
    print(f"selected read / MCAP records only: {ms[SELECTED] / ms[RECORDS]:.2f}x wall")
    print(
        f"200 such episodes, projected: {0.2 * ms[SELECTED]:.1f} s selected, "
        f"{0.2 * ms[FULL]:.1f} s full, {0.2 * ms[BEFORE]:.1f} s before"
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
