"""Every camera frame of an export, decoded once and kept in memory at a policy's size.

A policy that reads images (SmolVLA) would otherwise decode two video frames per sample per
step; here each episode's frames are decoded in one pass (lerobot's ``decode_video_frames``,
PyAV) and resized with the policy's own ``resize_with_pad``, so a training frame is what the
policy makes of a camera image at inference. uint8, (frames, 3, size, size): 50
demonstrations of 224x224 at 30 Hz (17,000 frames) take 52 MB per camera at 32 px.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from core.errors import InputFileError


def decode_camera(ds, key: str, size: int, log: Callable[[str], None] = print) -> np.ndarray:
    """``key``'s frames for every row of ``ds`` (in row order), (N, 3, size, size) uint8."""
    from lerobot.datasets.video_utils import decode_video_frames
    from lerobot.policies.common.vla_utils import resize_with_pad

    rows = ds.hf_dataset.with_format("numpy")
    episodes = np.asarray(rows["episode_index"])
    stamps = np.asarray(rows["timestamp"], dtype=float)
    out = np.zeros((len(episodes), 3, size, size), dtype=np.uint8)
    for e in np.unique(episodes).tolist():
        where = np.flatnonzero(episodes == e)
        meta = ds.meta.episodes[e]
        start = float(meta[f"videos/{key}/from_timestamp"])
        path = ds.root / ds.meta.get_video_file_path(e, key)
        try:
            frames = decode_video_frames(
                path, (start + stamps[where]).tolist(), ds.tolerance_s, backend="pyav"
            )
        except (OSError, RuntimeError, ValueError, AssertionError) as exc:
            raise InputFileError(path, f"cannot decode episode {e} of {key} ({exc})") from None
        frames = resize_with_pad(frames.float(), size, size, pad_value=0)
        out[where] = (frames.clamp(0, 1) * 255).round().to(torch.uint8).numpy()
    log(f"{ds.root}: {key} decoded once, {len(out)} frames at {size} px")
    return out
