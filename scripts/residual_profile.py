"""What does a residual ask of the tool along z, as the contact force grows?

``uv run python scripts/residual_profile.py RES [--bins 5 | --edges 0 6 12 ...]``: for every
contact sample of a joint-space residual dataset, z(step + target) - z(step), mapped through
the tool's forward kinematics: what the adapter is trained to add.

``uv run python scripts/residual_profile.py --trials T.mcap ... --backbone SPEC``: the same for
recorded closed-loop trials, z(commanded) - z(backbone step), with the backbone's chunks
recomputed from the recorded state at every 50th sample (without the policy's perception
noise): what the adapter did add. A backbone-alone trial gives about 0, a check of the method.

It prints the mean and 10th/90th percentiles in bins of the external joint torque norm
(equal counts, or ``--edges`` in Nm). Negative means "press deeper than the backbone";
positive means "back off".
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from core.errors import VtbError
from dataset.backbone import Backbone
from dataset.backbones.registry import make_backbone
from dataset.contact import ContactDetector
from dataset.features import ENV_STATE, STATE, joint_state
from dataset.residuals.spaces import ChunkKinematics
from dataset.residuals.store import MANIFEST, ResidualEpisode, read_json
from recorder.reader import read_episode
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


def trial_residuals(paths: list[Path], backbone: Backbone) -> tuple[np.ndarray, np.ndarray]:
    """(dz m, |tau_ext| Nm) per contact sample of recorded trials (contact as in the dataset)."""
    detect = ContactDetector()
    dz, torque = [], []
    for path in paths:
        ep = read_episode(path, images=False)
        if ep.header is None:
            raise VtbError(f"{path}: has no episode header")
        kinematics = ChunkKinematics(TASKS.create(ep.header.task).tool)
        visible = np.array(list(ep.header.visible.values())[:2])
        h = backbone.horizon
        contact = detect(ep.wrench_ext)
        for i in range(0, len(ep), h):
            obs = {
                STATE: joint_state(ep.q[i]),
                ENV_STATE: visible,
                "task": ep.header.instruction,
            }
            n = min(h, len(ep) - i)
            chunk = np.asarray(backbone.predict_chunk(obs), dtype=float)[:n]
            tau = np.linalg.norm(ep.tau_ext[i : i + n], axis=1)
            rows = contact[i : i + n]
            dz.append(
                (ep.pose_desired[i : i + n, 2] - kinematics.joint_to_cartesian(chunk)[:, 2])[rows]
            )
            torque.append(tau[rows])
    dz_all = np.concatenate(dz) if dz else np.zeros(0)
    if not len(dz_all):
        raise VtbError("the trials have no contact samples")
    return dz_all, np.concatenate(torque)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("residuals", type=Path, nargs="?", help="residual dataset folder")
    parser.add_argument("--trials", type=Path, nargs="+", help="recorded closed-loop trials")
    parser.add_argument("--backbone", help="the trials' backbone spec, e.g. lerobot:PATH")
    parser.add_argument("--bins", type=int, default=5)
    parser.add_argument("--edges", type=float, nargs="+", help="torque bin edges, Nm")
    args = parser.parse_args(argv)
    if (args.residuals is None) == (args.trials is None) or (args.trials and not args.backbone):
        parser.error("give RES, or --trials with --backbone")
    try:
        if args.trials:
            dz, torque = trial_residuals(args.trials, make_backbone(args.backbone))
        else:
            dz, torque = z_residuals(args.residuals)
    except (VtbError, OSError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(dz)} contact samples, mean z residual {100 * dz.mean():+.2f} cm")
    edges = args.edges or np.percentile(torque, np.linspace(0, 100, args.bins + 1)).tolist()
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (torque >= lo) & (torque <= hi)
        if not m.any():
            continue
        p10, p90 = np.percentile(100 * dz[m], [10, 90])
        print(
            f"|tau_ext| {lo:5.1f}-{hi:5.1f} Nm: mean {100 * dz[m].mean():+.2f} cm, "
            f"p10 {p10:+.2f}, p90 {p90:+.2f} ({m.sum()} samples)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
