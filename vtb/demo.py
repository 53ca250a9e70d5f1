"""``vtb demo``: record one scripted teleoperation episode of the default task and read it back."""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

from core.errors import OutputExistsError, require_writable
from core.partial import partial_path
from teleop.cli import describe
from teleop.tasks.registry import DEFAULT_TASK, TASKS

# The simulation and the recorder load inside the command, after its input is checked:
# building the parser, and so ``vtb --help``, imports none of them.


def _cmd_demo(args: argparse.Namespace) -> int:
    TASKS.create(args.task)
    out = Path(args.out)
    if out.exists():
        raise OutputExistsError(out)
    require_writable("--out", out)
    import numpy as np

    from recorder.reader import read_episode
    from recorder.record import episode_id, record_episode
    from recorder.verify import verify_file
    from teleop.session import Episode

    work = partial_path(out)
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    from teleop import kernels

    cold = not kernels.cached()  # the first run in a checkout: numba compiles the loop's kernels
    if cold:
        print("compiling the 1 kHz loop's kernels (once per checkout)...", flush=True)
    took = kernels.warm_up(args.task)  # compiles, or loads the cache: outside the speed line
    if cold:
        print(f"compiled in {took:.1f} s; later runs load them from the cache", flush=True)
    start = time.perf_counter()  # the speed line counts the episode alone, not the compile
    mcap_path = work / f"{episode_id(args.task, args.seed)}.mcap"
    with Episode(args.task, args.seed) as episode:
        print(f"task {args.task}: {episode.task.instruction!r}, seed {args.seed}")

        def show(t: float) -> None:
            if round(t * 30) % 30 == 0:
                f = episode.follower
                print(
                    f"  t={t:5.1f} s {episode.source.phase:<9} fz_est={f.wrench_ext[2]:7.2f} N "
                    f"cue={episode.progress.phase_cue:.2f}",
                    flush=True,
                )

        summary = record_episode(episode, mcap_path, on_sample=show)
    wall = time.perf_counter() - start
    print(describe(summary.result))
    print(
        f"{summary.result.duration:.1f} s simulated and recorded in {wall:.1f} s "
        f"({summary.result.duration / wall:.1f}x real time)"
    )
    recorded = read_episode(mcap_path)
    offset = recorded.pose_desired[:, 2] - recorded.pose_executed[:, 2]
    k = int(np.argmax(np.abs(offset)))
    print(
        f"read back {len(recorded)} samples; peak desired-minus-executed z offset "
        f"{100 * offset[k]:.2f} cm at t={recorded.time[k]:.2f} s, where fz_est="
        f"{recorded.wrench_ext[k, 2]:.1f} N and fz_true={recorded.contact_wrench[k, 2]:.1f} N"
    )
    for name, frames in recorded.images.items():
        (work / f"{name}_at_peak_offset.jpg").write_bytes(frames[k])
    from viewer.plot import plot_profiles  # matplotlib and Rerun load only for the demo
    from viewer.profiles import z_profile
    from viewer.view import save_view

    plot_profiles([z_profile(recorded)], work / "z_profile.png")
    save_view([recorded], work / f"{mcap_path.stem}.rrd")
    work.rename(out)
    print(verify_file(out / mcap_path.name).line())
    print(
        f"wrote {out}/: {mcap_path.name}, {mcap_path.stem}.rrd, z_profile.png and the camera "
        f"frames at the peak offset"
    )
    print(f"open the episode in Rerun with: uv run rerun {out / (mcap_path.stem + '.rrd')}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="record one scripted teleoperation episode and read it back")
    p.add_argument("--task", default=DEFAULT_TASK, help=f"one of: {', '.join(TASKS.names())}")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--out", default="out/demo", help="output folder; must not exist")
    p.set_defaults(func=_cmd_demo)
