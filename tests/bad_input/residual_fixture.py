"""A tiny synthetic residual set, in the layout ``vtb residuals`` writes, built in milliseconds.

Joint space: 8-D chunks of H = 50 steps, 7-D torque windows of n = 50 readings, contact in the
second half of each episode, a hidden-parameter table for the privileged bound. The values are
random; the bad-input tests only need a set every command accepts.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dataset.residuals.spaces import JOINT_NAMES
from dataset.residuals.store import ResidualEpisode

HORIZON = 50
WINDOW = 50
FORCE_NAMES = [f"tau_ext_panda_joint{i}" for i in range(1, 8)]


def _describe(x: np.ndarray) -> dict:
    return {
        "mean": x.mean(0).tolist(),
        "std": np.maximum(x.std(0), 1e-8).tolist(),
        "min": x.min(0).tolist(),
        "max": x.max(0).tolist(),
    }


def synthetic_residuals(root: Path, episodes: int = 4, frames: int = 40, seed: int = 0) -> Path:
    """Write a residual set of ``episodes`` episodes of ``frames`` frames (stride 2) at ``root``."""
    rng = np.random.default_rng(seed)
    (root / "episodes").mkdir(parents=True)
    kept = []
    for e in range(episodes):
        start = np.arange(0, frames, 2)
        chunks = rng.normal(0, 0.1, (len(start), HORIZON, 8))
        contact = np.arange(frames) >= frames // 2
        targets = np.full_like(chunks, np.nan)
        for c, t in enumerate(start):
            f = t + np.arange(HORIZON)
            ok = f < frames
            targets[c, ok] = np.where(contact[f[ok], None], rng.normal(0, 0.01, (ok.sum(), 8)), 0)
        episode = ResidualEpisode(chunks, start, targets, rng.normal(0, 1, (frames, 7)), contact)
        episode.save(root / "episodes" / f"{e:06d}.npz")
        kept.append(episode)
    valid = np.concatenate([k.targets[np.isfinite(k.targets[..., 0])] for k in kept])
    in_contact = valid[np.abs(valid).sum(1) > 0]
    stats = {
        "chunk": _describe(np.concatenate([k.chunks.reshape(-1, 8) for k in kept])),
        "forces": _describe(np.concatenate([k.forces for k in kept])),
        "target_contact": _describe(in_contact),
        "target_abs_p99_contact": np.percentile(np.abs(in_contact), 99, axis=0).tolist(),
        "samples": int(len(valid)),
        "contact_samples": int(len(in_contact)),
    }
    manifest = {
        "backbone": "hold:50",
        "target": "desired",
        "space": "joint",
        "source": {"root": str(root / "no-export"), "repo_id": "local/vtb", "episodes": []},
        "tasks": ["pump_bottle"],
        "counts": {
            "episodes": episodes,
            "chunks": int(sum(len(k.chunks) for k in kept)),
            "samples": stats["samples"],
            "contact_samples": stats["contact_samples"],
        },
        "action_names": list(JOINT_NAMES),
        "force_names": FORCE_NAMES,
        "config": {"horizon": HORIZON, "window": WINDOW, "stride": 2, "latency": 0},
    }
    (root / "manifest.json").write_text(json.dumps(manifest, indent=1))
    (root / "stats.json").write_text(json.dumps(stats, indent=1))
    hidden = {
        "privileged": True,
        "task": "pump_bottle",
        "names": ["full_force", "preload"],
        "episodes": {str(e): [30.0 + 5 * e, 10.0 + e] for e in range(episodes)},
    }
    (root / "hidden.json").write_text(json.dumps(hidden))
    return root
