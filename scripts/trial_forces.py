"""Why did a method fail? Per-trial contact figures read back from the recorded MCAPs.

Run: ``uv run python scripts/trial_forces.py study/*/eval_*.json [--demos FOLDER]``.
For each (task, method) it prints, per trial: the outcome, when contact began (estimated tool
force above 3 N), the time spent in contact, the peak pushing force along z with the lateral
force and the tool's distance from the visible target at that moment, and the deepest
desired-minus-executed z offset; ``--demos`` prints the same for recorded demonstrations.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from recorder.reader import episode_files, read_episode
from teleop.errors import VtbError
from viewer.profiles import z_profile

CONTACT_N = 3.0
"""N of estimated pushing force that counts as contact (the residual dataset's threshold)."""


def _target_xy(visible: dict[str, float]) -> np.ndarray | None:
    """The task object's visible (x, y), m: the one pair of ``*_x`` / ``*_y`` keys."""
    names = [k[:-2] for k in visible if k.endswith("_x") and f"{k[:-2]}_y" in visible]
    return np.array([visible[f"{names[0]}_x"], visible[f"{names[0]}_y"]]) if names else None


def figures(path: str | Path) -> str:
    episode = read_episode(path, images=False)
    p = z_profile(episode)
    push = -p.force_est
    touching = np.nonzero(push > CONTACT_N)[0]
    onset = f"{p.time[touching[0]]:5.1f}" if len(touching) else "    -"
    dt = float(np.median(np.diff(p.time))) if len(p.time) > 1 else 0.0
    peak = int(np.argmax(push))
    lateral = float(np.linalg.norm(episode.wrench_ext[peak, :2]))
    target = _target_xy(episode.header.visible) if episode.header is not None else None
    miss = (
        f", {100 * np.linalg.norm(episode.pose_executed[peak, :2] - target):4.1f} cm off target"
        if target is not None
        else ""
    )
    return (
        f"contact at {onset} s, {len(touching) * dt:5.1f} s in contact, "
        f"peak {push[peak]:5.1f} N (lateral {lateral:4.1f} N{miss}), "
        f"offset {100 * p.offset.min():5.1f} cm, {p.time[-1]:5.1f} s long"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="*", help="JSON files written by vtb eval / benchmark")
    parser.add_argument("--demos", nargs="*", default=[], help="MCAP files or folders")
    args = parser.parse_args(argv)
    try:
        for result in args.results:
            for entry in json.loads(Path(result).read_text()):
                print(f"{entry['task']} / {entry['method']}")
                for o in entry["outcomes"]:
                    mark = "strict" if o["strict"] else "loose " if o["loose"] else "failed"
                    print(f"  seed {o['seed']} {mark}: {figures(o['file'])}")
        for path in episode_files(args.demos) if args.demos else []:
            print(f"  demo {Path(path).stem}: {figures(path)}")
    except (VtbError, OSError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
