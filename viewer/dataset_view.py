"""A LeRobot dataset episode in Rerun: every scalar column, and the camera videos."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from core.errors import ConfigError, OutputExistsError
from core.partial import partial_path
from dataset.lerobot_root import open_dataset
from recorder.messages import encode_jpeg
from viewer.rerun_log import TIMELINE
from viewer.view import APPLICATION_ID

BOOKKEEPING = {"timestamp", "frame_index", "episode_index", "index", "task_index"}


def save_dataset_view(
    root: str | Path,
    episode: int,
    out: str | Path,
    *,
    repo_id: str = "local/vtb",
    images: bool = True,
) -> list[str]:
    """Write an .rrd of one episode; returns the scalar columns it logged."""
    root, out = Path(root), Path(out)
    if out.exists():
        raise OutputExistsError(out)
    ds = open_dataset(root, repo_id)
    total = ds.meta.total_episodes
    if not 0 <= episode < total:
        raise ConfigError(f"--episode must be in 0..{total - 1}, got {episode}")
    bounds = ds.meta.episodes[episode]
    start, stop = int(bounds["dataset_from_index"]), int(bounds["dataset_to_index"])
    rows = ds.hf_dataset.select(range(start, stop)).with_format("numpy")
    times = [rr.TimeColumn(TIMELINE, duration=np.asarray(rows["timestamp"], dtype=float))]
    base = f"dataset/episode_{episode:06d}"
    tmp = partial_path(out)
    tmp.unlink(missing_ok=True)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"{root.name}_{episode}")
    scalar_keys = [
        k
        for k, f in ds.meta.features.items()
        if f["dtype"] not in ("video", "image", "string") and k not in BOOKKEEPING
    ]
    video_keys = [k for k, f in ds.meta.features.items() if f["dtype"] == "video"]
    views = [rrb.TimeSeriesView(name=k, origin=f"/{base}/{k}") for k in scalar_keys]
    cams = [rrb.Spatial2DView(name=k, origin=f"/{base}/{k}") for k in video_keys] if images else []
    rec.save(
        tmp,
        default_blueprint=rrb.Blueprint(
            rrb.Horizontal(
                rrb.Vertical(*cams) if cams else rrb.TextDocumentView(origin="/"),
                rrb.Grid(*views),
                column_shares=[1, 3],
            )
        ),
    )
    for key in scalar_keys:
        values = np.asarray(rows[key], dtype=float).reshape(stop - start, -1)
        names = ds.meta.features[key].get("names") or []
        rec.send_columns(f"{base}/{key}", indexes=times, columns=rr.Scalars.columns(scalars=values))
        if isinstance(names, list) and len(names) == values.shape[1]:
            rec.log(f"{base}/{key}", rr.SeriesLines(names=[str(n) for n in names]), static=True)
    if images:
        frames: dict[str, list[bytes]] = {k: [] for k in video_keys}
        for i in range(start, stop):
            item = ds[i]
            for key in video_keys:
                rgb = (item[key].numpy().transpose(1, 2, 0) * 255).round().astype(np.uint8)
                frames[key].append(encode_jpeg(rgb, 90))
        for key, blobs in frames.items():
            rec.send_columns(
                f"{base}/{key}",
                indexes=times,
                columns=rr.EncodedImage.columns(blob=blobs, media_type=["image/jpeg"] * len(blobs)),
            )
    rec.flush()
    rec.disconnect()
    tmp.rename(out)
    return scalar_keys
