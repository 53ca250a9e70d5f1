"""Small JPEG thumbnails at one instant of an episode: the only images a gallery decodes."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from core.errors import InputFileError
from dataset.features import image_key
from recorder.reader import read_episode

WIDTH = 160
"""px, a thumbnail's width at most (the height keeps the camera's aspect)."""
QUALITY = 80
CAMERA = "left"


def small_jpeg(rgb: np.ndarray) -> bytes:
    """JPEG bytes of an RGB (H, W, 3) uint8 image shrunk to at most WIDTH px wide."""
    h, w = rgb.shape[:2]
    if w > WIDTH:
        rgb = cv2.resize(rgb, (WIDTH, max(1, round(h * WIDTH / w))), interpolation=cv2.INTER_AREA)
    ok, data = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, QUALITY])
    if not ok:
        raise ValueError("JPEG encoding failed")
    return data.tobytes()


def recording_frame(path: Path, time: float) -> np.ndarray | None:
    """RGB of the recording's left camera at the sample nearest ``time`` s; None without it."""
    ep = read_episode(path)
    frames = ep.images.get(CAMERA)
    if not frames:
        return None
    k = int(np.argmin(np.abs(ep.time - time)))
    image = cv2.imdecode(np.frombuffer(frames[k], np.uint8), cv2.IMREAD_COLOR)
    return None if image is None else image[:, :, ::-1]


def _video_spans(root: Path) -> dict[int, tuple[Path, float]]:
    """episode index -> (its left-camera video file, its start in that file, s)."""
    import json

    import pyarrow.parquet as pq

    info = json.loads((root / "meta/info.json").read_text())
    key = image_key(CAMERA)
    prefix = f"videos/{key}/"
    files = sorted((root / "meta/episodes").glob("*/*.parquet"))
    columns = [
        "episode_index",
        f"{prefix}chunk_index",
        f"{prefix}file_index",
        f"{prefix}from_timestamp",
    ]
    try:
        table = pq.read_table(files, columns=columns)
    except (OSError, ValueError, KeyError) as exc:
        raise InputFileError(root / "meta/episodes", f"no video index ({exc})") from None
    pattern = info.get("video_path", "")
    out = {}
    for row in table.to_pylist():
        chunk, file = row[f"{prefix}chunk_index"], row[f"{prefix}file_index"]
        video = root / pattern.format(video_key=key, chunk_index=chunk, file_index=file)
        out[int(row["episode_index"])] = (video, float(row[f"{prefix}from_timestamp"]))
    return out


class ExportFrames:
    """Frames of an export's left camera, decoded one at a time with PyAV."""

    def __init__(self, root: Path) -> None:
        self._spans = _video_spans(root)

    def frame(self, episode: int, time: float) -> np.ndarray | None:
        import av

        span = self._spans.get(episode)
        if span is None or not span[0].exists():
            return None
        video, start = span
        target = start + time
        with av.open(str(video)) as container:
            stream = container.streams.video[0]
            base = float(stream.time_base)
            container.seek(int(target / base), stream=stream, backward=True, any_frame=False)
            best = None
            for frame in container.decode(stream):
                best = frame
                if frame.pts is not None and frame.pts * base >= target - 0.5 / 30.0:
                    break
            return None if best is None else best.to_ndarray(format="rgb24")
