"""What does a residual dataset ask the adapter to do along z, as the contact force grows?

Run: ``uv run python scripts/residual_profile.py RES [--bins 5]``. For every contact sample of
a joint-space residual dataset it maps the backbone's step and the target (step + residual)
through the tool's forward kinematics, and prints the mean and 10th/90th percentiles of
z(target) - z(step) in bins of the external joint torque norm (equal counts). Negative means
"press deeper than the backbone"; positive means "back off".
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from dataset.action_space import ChunkKinematics
from dataset.residual_store import MANIFEST, ResidualEpisode, read_json
from teleop.errors import VtbError
from teleop.tasks.registry import TASKS


def z_residuals(res: Path, every: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """(dz m, |tau_ext| Nm) per contact sample of every ``every``-th chunk."""
    manifest = read_json(res / MANIFEST)
    if manifest["space"] != "joint" or len(manifest["tasks"]) != 1:
        raise VtbError(f"{res}: needs a joint-space residual dataset of one task")
    kinematics = ChunkKinematics(TASKS.create(manifest["tasks"][0]).tool)
    dz, torque = [], []
    for path in sorted((res / "episodes").glob("*.npz")):
        ep = ResidualEpisode.load(path)
        for c in range(0, len(ep.chunks), every):
            target = ep.targets[c]
            rows = np.nonzero(np.isfinite(target[:, 0]) & np.any(target != 0.0, axis=1))[0]
            if not len(rows):
                continue
            chunk = ep.chunks[c][rows]
            dz.append(
                kinematics.joint_to_cartesian(chunk + target[rows])[:, 2]
                - kinematics.joint_to_cartesian(chunk)[:, 2]
            )
            frames = np.minimum(ep.start[c] + rows, len(ep.forces) - 1)
            torque.append(np.linalg.norm(ep.forces[frames], axis=1))
    if not dz:
        raise VtbError(f"{res}: has no contact samples")
    return np.concatenate(dz), np.concatenate(torque)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("residuals", type=Path, help="residual dataset folder (vtb residuals)")
    parser.add_argument("--bins", type=int, default=5)
    args = parser.parse_args(argv)
    try:
        dz, torque = z_residuals(args.residuals)
    except (VtbError, OSError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(dz)} contact samples, mean z residual {100 * dz.mean():+.2f} cm")
    edges = np.percentile(torque, np.linspace(0, 100, args.bins + 1))
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (torque >= lo) & (torque <= hi)
        p10, p90 = np.percentile(100 * dz[m], [10, 90])
        print(
            f"|tau_ext| {lo:5.1f}-{hi:5.1f} Nm: mean {100 * dz[m].mean():+.2f} cm, "
            f"p10 {p10:+.2f}, p90 {p90:+.2f} ({m.sum()} samples)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
