"""The felt signature of completion: pushing force against press depth, from recorded demos.

Run: ``uv run python scripts/felt_signature.py DEMO_DIR_OR_FILES... --out felt.png``. One panel
per task: the estimated pushing force (-F_z, N) against the visible completion (the pump's
stroke, the plug's depth, the rocker's angle, as a fraction) from first contact to release,
one line per demo. The pump and the plug click shortly before their end stop (the force falls,
then rises again on the stop); the rocker snaps over its detent.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from core.errors import OutputExistsError, VtbError  # noqa: E402
from recorder.reader import episode_files, read_episode  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("inputs", nargs="+", help="recordings or folders of recordings")
    parser.add_argument("--out", required=True, help="PNG file; must not exist")
    args = parser.parse_args()
    out = Path(args.out)
    try:
        if out.exists():
            raise OutputExistsError(out)
        files = episode_files([Path(p) for p in args.inputs])
        by_task = defaultdict(list)
        for path in files:
            ep = read_episode(path, images=False)
            if ep.header is not None and ep.header.task != "clean_whiteboard":
                by_task[ep.header.task].append(ep)
    except VtbError as exc:
        raise SystemExit(f"felt_signature: error: {exc}") from None
    if not by_task:
        raise SystemExit("felt_signature: error: no pressing-task recordings among the inputs")
    fig, axes = plt.subplots(1, len(by_task), figsize=(5 * len(by_task), 4), squeeze=False)
    for ax, (task, episodes) in zip(axes[0], sorted(by_task.items()), strict=True):
        for ep in episodes:
            touched = ep.contact.nonzero()[0]
            if len(touched) == 0:
                continue
            end = ep.phase.index("release") if "release" in ep.phase else len(ep) - 1
            span = slice(int(touched[0]), end + 1)
            ax.plot(ep.cue[span], -ep.wrench_ext[span, 2], lw=1, alpha=0.8)
        ax.set_title(f"{task} ({len(episodes)} demos)")
        ax.set_xlabel("visible completion (fraction of the stroke)")
        ax.set_ylabel("estimated pushing force -F_z (N)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
