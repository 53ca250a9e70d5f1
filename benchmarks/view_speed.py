"""Episode to .rrd: wall seconds to turn a recorded 60 s episode into a Rerun file with
``send_columns`` (the viewer's path), against logging the same scalars and images row by row
with ``rr.log`` measured in the same run.

Run: ``uv run python benchmarks/view_speed.py``. It first records a 60 s flip_rocker_switch
episode (the operator holds still after flipping) into a temporary folder.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: headless rendering
os.environ.setdefault("LP_NUM_THREADS", "0")

import rerun as rr  # noqa: E402

from recorder.reader import read_episode  # noqa: E402
from recorder.record import record_episode  # noqa: E402
from teleop.command_source import CommandSource  # noqa: E402
from teleop.config import TeleopConfig  # noqa: E402
from teleop.session import Episode  # noqa: E402
from viewer.view import save_view  # noqa: E402


class NeverDone(CommandSource):
    """Wraps a source and keeps the episode running until its time limit."""

    def __init__(self, inner: CommandSource) -> None:
        self.inner = inner

    def reset(self, follower):
        self.inner.reset(follower)

    def step(self, follower, visible_cue):
        return self.inner.step(follower, visible_cue)

    def leader_state(self):
        return self.inner.leader_state()

    @property
    def phase(self) -> str:
        return self.inner.phase


def row_by_row(episode, out: Path) -> None:
    rec = rr.RecordingStream("vtb_row_by_row")
    rec.save(out)
    for i, t in enumerate(episode.time):
        rec.set_time("time", duration=float(t))
        rec.log("force/fz_est", rr.Scalars(episode.wrench_ext[i, 2]))
        rec.log("force/fz_true", rr.Scalars(episode.contact_wrench[i, 2]))
        rec.log("pose/z_desired", rr.Scalars(episode.pose_desired[i, 2]))
        rec.log("pose/z_executed", rr.Scalars(episode.pose_executed[i, 2]))
        rec.log("joints/q", rr.Scalars(episode.q[i, :7]))
        rec.log("joints/tau_ext", rr.Scalars(episode.tau_ext[i]))
        for name, frames in episode.images.items():
            rec.log(f"cameras/{name}", rr.EncodedImage(contents=frames[i], media_type="image/jpeg"))
    rec.flush()
    rec.disconnect()


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        config = TeleopConfig(max_duration=60.0)
        episode = Episode("flip_rocker_switch", 0, config)
        episode.source = NeverDone(episode.source)
        with episode:
            record_episode(episode, folder / "long.mcap")
        recorded = read_episode(folder / "long.mcap")
        first = time.perf_counter()
        save_view([recorded], folder / "warmup.rrd")  # pays pyarrow's one-time pandas import
        first = time.perf_counter() - first
        start = time.perf_counter()
        save_view([recorded], folder / "columns.rrd")
        columns = time.perf_counter() - start
        start = time.perf_counter()
        row_by_row(recorded, folder / "rows.rrd")
        rows = time.perf_counter() - start
        print(f"episode: {recorded.time[-1]:.1f} s, {len(recorded)} samples, 2 cameras")
        print(f"send_columns view: {columns:.3f} s (first call in a process: {first:.3f} s)")
        print(f"row-by-row rr.log baseline: {rows:.3f} s; ratio {rows / columns:.1f}x")


if __name__ == "__main__":
    main()
