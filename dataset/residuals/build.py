"""Build a residual-target dataset from an exported LeRobot dataset and a frozen backbone."""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np
from tqdm import tqdm

from core.errors import ConfigError, EmptyInputError, require_output
from dataset.backbone import Backbone
from dataset.features import (
    ACTION,
    EE_POSE,
    EE_POSE_DESIRED,
    EFFORT,
    INTERVENING,
    STATE,
    WRENCH,
)
from dataset.force_state import PLAIN_STATE_NAMES, reads_force, state_layout, state_with_force
from dataset.lerobot_root import open_dataset
from dataset.residuals.choices import Space, Target
from dataset.residuals.config import ResidualConfig
from dataset.residuals.spaces import CARTESIAN_NAMES, JOINT_NAMES, ChunkKinematics, pose_to_vector
from dataset.residuals.store import MANIFEST, STATS, ResidualEpisode
from dataset.sources import read_sources
from teleop.tasks.registry import TASKS


def _columns(ds, start: int, stop: int, keys) -> dict[str, np.ndarray]:
    """Rows ``start:stop`` of each column, read as one slice (not row by row: 40x faster)."""
    rows = ds.hf_dataset.with_format("numpy")[start:stop]
    return {k: np.asarray(rows[k], dtype=float) for k in keys}


ARRAY_KEYS = (STATE, ACTION, WRENCH, EFFORT, EE_POSE, EE_POSE_DESIRED)


def _observations(ds, start: int, stop: int, backbone: Backbone) -> list[dict]:
    """Per-frame observations with the backbone's keys (videos decoded only if it reads them);
    a backbone whose state has force gets it built from the wrench and effort columns."""
    keys = backbone.input_keys
    missing = sorted(k for k in keys if k not in ds.meta.features)
    if missing:
        raise ConfigError(f"the backbone reads features the dataset lacks: {', '.join(missing)}")
    visual = sorted(k for k in keys if k.startswith("observation.images."))
    columns = _columns(ds, start, stop, [*sorted(keys - set(visual)), "task_index"])
    task_index = columns.pop("task_index")
    if STATE in columns and reads_force(backbone.state_names):
        stored = ds.meta.features[STATE]
        if state_layout(stored.get("names"), int(stored["shape"][0])) == PLAIN_STATE_NAMES:
            parts = _columns(ds, start, stop, (WRENCH, EFFORT))
            columns[STATE] = state_with_force(columns[STATE], parts[WRENCH], parts[EFFORT])
    tasks = ds.meta.tasks.index
    out = []
    for f in range(stop - start):
        obs: dict = {k: v[f] for k, v in columns.items()}
        obs["task"] = str(tasks[int(task_index[f])])
        if visual:
            item = ds[start + f]
            obs.update({k: item[k].numpy() for k in visual})
        out.append(obs)
    return out


def _targets_series(arrays, config: ResidualConfig, home) -> np.ndarray:
    action = arrays[ACTION]
    if config.space is Space.JOINT:
        if config.target is Target.DESIRED:
            return action
        return np.column_stack([arrays[STATE][:, :7], action[:, 7]])
    pose = arrays[EE_POSE_DESIRED] if config.target is Target.DESIRED else arrays[EE_POSE]
    return np.column_stack([pose_to_vector(pose, home), action[:, 7]])


def build_episode(
    backbone: Backbone,
    observations: list[dict],
    arrays: dict[str, np.ndarray],
    config: ResidualConfig,
    kinematics: ChunkKinematics | None,
    keep: np.ndarray | None = None,
) -> ResidualEpisode:
    """Chunks, targets and forces of one episode (see ``ResidualConfig`` for alignment).
    ``keep`` (N,) bool: frames whose targets are used; the others are NaN (left out)."""
    n = len(observations)
    h = config.horizon
    home = kinematics.home if kinematics is not None else None
    target = _targets_series(arrays, config, home)
    contact = config.contact(arrays[WRENCH])
    forces = arrays[EFFORT] if config.space is Space.JOINT else arrays[WRENCH]
    starts = np.arange(0, n, config.stride)
    chunks = np.zeros((len(starts), h, target.shape[1]))
    targets = np.full_like(chunks, np.nan)
    predicted = np.asarray(backbone.predict_chunks([observations[t] for t in starts]), float)
    if predicted.ndim != 3 or predicted.shape[1] < h or predicted.shape[2] != 8:
        raise ConfigError(
            f"backbone {backbone.id} gave chunks of shape {predicted.shape[1:]}, "
            f"expected ({h} or more, 8)"
        )
    for c, t in enumerate(starts):
        chunk = predicted[c, :h]
        if kinematics is not None:
            chunk = kinematics.joint_to_cartesian(chunk)
        chunks[c] = chunk
        frames = t + config.latency + np.arange(h)
        ok = frames < n
        f = frames[ok]
        targets[c, ok] = np.where(contact[f, None], target[f] - chunk[ok], 0.0)
        if keep is not None:
            targets[c, np.flatnonzero(ok)[~keep[f]]] = np.nan
    return ResidualEpisode(chunks, starts + config.latency, targets, forces, contact)


PASSIVE_STREAM = 0xC0AA
"""Seed key of the per-episode draw of the passive frames kept (``passive_weight``)."""


def passive_keep(intervening: np.ndarray, weight: float, episode: int) -> np.ndarray | None:
    """Frames kept of a correction episode: every intervened frame, and each passive frame
    with probability ``weight`` (seeded by the episode index); None keeps all."""
    if weight >= 1.0:
        return None
    rng = np.random.default_rng([episode, PASSIVE_STREAM])
    return intervening | (rng.random(len(intervening)) < weight)


def residual_stats(episodes: list[ResidualEpisode]) -> dict:
    """The ``stats.json`` of a set of residual episodes."""
    chunks = np.concatenate([e.chunks.reshape(-1, e.chunks.shape[-1]) for e in episodes])
    forces = np.concatenate([e.forces for e in episodes])
    valid = np.concatenate([e.targets[np.isfinite(e.targets[..., 0])] for e in episodes])
    in_contact = np.concatenate(
        [
            e.contact[
                np.clip(e.start[:, None] + np.arange(e.targets.shape[1]), 0, len(e.contact) - 1)
            ][np.isfinite(e.targets[..., 0])]
            for e in episodes
        ]
    )
    contact_targets = valid[in_contact] if in_contact.any() else np.zeros((1, valid.shape[1]))

    def describe(x: np.ndarray) -> dict:
        return {
            "mean": x.mean(0).tolist(),
            "std": np.maximum(x.std(0), 1e-8).tolist(),
            "min": x.min(0).tolist(),
            "max": x.max(0).tolist(),
        }

    return {
        "chunk": describe(chunks),
        "forces": describe(forces),
        "target_contact": describe(contact_targets),
        "target_abs_p99_contact": np.percentile(np.abs(contact_targets), 99, axis=0).tolist(),
        "samples": int(len(valid)),
        "contact_samples": int(in_contact.sum()),
    }


def build_residuals(
    root: str | Path,
    backbone: Backbone,
    out: str | Path,
    config: ResidualConfig,
    *,
    repo_id: str = "local/vtb",
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict:
    """Write the residual dataset of every episode in ``root``; returns the manifest."""
    root, out = Path(root), Path(out)
    require_output("--out", out)  # it must not exist
    if backbone.horizon < config.horizon:
        raise ConfigError(
            f"backbone {backbone.id} predicts {backbone.horizon} steps, "
            f"--horizon asks for {config.horizon}"
        )
    ds = open_dataset(root, repo_id)
    config.require_corrections(root, ds.meta.features)
    sources = read_sources(root)
    tasks = sorted({s.episode_id.rsplit("_", 1)[0] for s in sources}) or ["pump_bottle"]
    kinematics = None
    if config.space is Space.CARTESIAN:
        if len(tasks) != 1:
            raise ConfigError(f"Cartesian residuals need one task per dataset, got {tasks}")
        kinematics = ChunkKinematics(TASKS.create(tasks[0]).tool)
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    (tmp / "episodes").mkdir(parents=True)
    shared = INTERVENING in ds.meta.features  # an export of correction episodes
    intervened = 0
    try:
        episodes = []
        bounds = ds.meta.episodes
        bar = tqdm(total=ds.meta.total_episodes, desc="residuals", unit="ep", disable=not progress)
        for i in range(ds.meta.total_episodes):
            start, stop = int(bounds[i]["dataset_from_index"]), int(bounds[i]["dataset_to_index"])
            arrays = _columns(ds, start, stop, ARRAY_KEYS)
            observations = _observations(ds, start, stop, backbone)
            keep = None
            if shared:
                flags = _columns(ds, start, stop, (INTERVENING,))[INTERVENING].reshape(-1) > 0.5
                intervened += int(flags.sum())
                keep = passive_keep(flags, config.passive_weight, i)
            episode = build_episode(backbone, observations, arrays, config, kinematics, keep)
            episode.save(tmp / "episodes" / f"{i:06d}.npz")
            episodes.append(episode)
            bar.update(1)
        bar.close()
        if shared and not any(np.isfinite(e.targets[..., 0]).any() for e in episodes):
            raise EmptyInputError(
                f"{root}: no sample kept, nothing to train on ({intervened} frames corrected, "
                f"--passive-weight {config.passive_weight})"
            )
        stats = residual_stats(episodes)
        manifest = {
            "backbone": backbone.id,
            "target": config.target.value,
            "space": config.space.value,
            "source": {
                "root": str(root.resolve()),
                "repo_id": repo_id,
                "episodes": [s.episode_id for s in sources],
            },
            "tasks": tasks,
            "counts": {
                "episodes": len(episodes),
                "chunks": int(sum(len(e.chunks) for e in episodes)),
                "samples": stats["samples"],
                "contact_samples": stats["contact_samples"],
                **({"intervened_frames": intervened} if shared else {}),
            },
            "action_names": JOINT_NAMES if config.space is Space.JOINT else CARTESIAN_NAMES,
            "force_names": (
                ds.meta.features[EFFORT]["names"]
                if config.space is Space.JOINT
                else ds.meta.features[WRENCH]["names"]
            ),
            "config": {
                **asdict(config),
                "target": config.target.value,
                "space": config.space.value,
            },
            "alignment": "chunk from the observation at frame t; step k is frame t + latency + k",
            "window_padding": "before the first frame, the first reading is repeated",
        }
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1))
        (tmp / STATS).write_text(json.dumps(stats, indent=1))
        tmp.rename(out)
        log(f"{out}: {manifest['counts']}")
        return manifest
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
