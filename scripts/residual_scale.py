"""How large a residual set's targets are, demonstrations against DAgger rollouts.

Run: ``uv run python scripts/residual_scale.py RES...``. For each residual set (``vtb
residuals``, or a DAgger round's ``residuals_desired``) prints, for its demonstrations and for
its rollouts (episode seeds from 50000, the DAgger rollout seeds), the episodes, the median
over episodes of the RMS of the non-zero targets (rad, joint space; targets are zero off
contact) and the largest target: labels that wind up give rollout targets far above the
demonstrations'.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from core.errors import InputFileError, VtbError
from dataset.residuals.store import ResidualEpisode, check_residual_set
from study.recipes.operator_dagger import ROLLOUT_SEED


def _scale(root: Path) -> dict[str, list[tuple[float, float]]]:
    """'demonstrations' / 'rollouts' -> (RMS, largest |target|) per episode, rad."""
    manifest, _ = check_residual_set(root)
    source = manifest.get("source")
    ids = source.get("episodes") if isinstance(source, dict) else None
    if not isinstance(ids, list) or len(ids) != manifest["counts"]["episodes"]:
        raise InputFileError(root / "manifest.json", "its source episodes and count differ")
    groups: dict[str, list[tuple[float, float]]] = {"demonstrations": [], "rollouts": []}
    for i, episode_id in enumerate(ids):
        targets = ResidualEpisode.load(root / "episodes" / f"{i:06d}.npz").targets
        values = np.abs(targets[np.isfinite(targets)])
        values = values[values > 0]
        rms = float(np.sqrt(np.mean(values**2))) if len(values) else 0.0
        largest = float(values.max()) if len(values) else 0.0
        tail = str(episode_id).rsplit("_", 1)[-1]
        if not tail.isdigit():
            raise InputFileError(root / "manifest.json", f"episode {episode_id!r} names no seed")
        seed = int(tail)
        groups["rollouts" if seed >= ROLLOUT_SEED else "demonstrations"].append((rms, largest))
    return groups


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sets", nargs="+", type=Path, help="residual set folders")
    args = parser.parse_args(argv)
    try:  # every set is checked and read before anything is printed
        scales = [(root, _scale(root)) for root in args.sets]
    except VtbError as exc:
        print(f"residual_scale: {exc}", file=sys.stderr)
        return 2
    print("| set | episodes | kind | median RMS (rad) | largest (rad) |")
    print("| --- | --- | --- | --- | --- |")
    for root, groups in scales:
        for kind, rows in groups.items():
            if rows:
                rms, largest = np.median([r[0] for r in rows]), max(r[1] for r in rows)
                print(f"| {root} | {len(rows)} | {kind} | {rms:.4f} | {largest:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
