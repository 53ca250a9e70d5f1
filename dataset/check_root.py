"""A LeRobot root checked whole before any long work reads it.

``residuals``, ``train-backbone``, ``view --dataset`` and export's append read a dataset for
minutes; a half-written parquet or a missing video would otherwise surface deep inside the
datasets library (``ArrowInvalid``, ``DatasetGenerationError``, "Cannot reach the hub in
offline mode"). Here every parquet file opens and holds its rows, the frames add up to the
metadata's count, every video the episode index names exists, and the data's columns are the
features the metadata lists; a failure is one line naming the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from core.errors import InputFileError

VIDEO = "video"


def _open(path: Path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        raise InputFileError(path, f"an incomplete or damaged parquet file ({exc})") from None


def _video_paths(root: Path, info: dict[str, Any], episodes, keys: list[str]) -> list[Path]:
    template = info.get("video_path")
    if not keys or not isinstance(template, str):
        return []
    paths = []
    columns = set(episodes.column_names)
    for key in keys:
        chunk, file = f"videos/{key}/chunk_index", f"videos/{key}/file_index"
        if chunk not in columns or file not in columns:
            continue  # an older layout: lerobot checks it itself
        for c, f in zip(episodes[chunk].to_pylist(), episodes[file].to_pylist(), strict=True):
            paths.append(root / template.format(video_key=key, chunk_index=c, file_index=f))
    return list(dict.fromkeys(paths))


def check_root(root: str | Path, info: dict[str, Any]) -> None:
    """Refuse ``root`` (its ``meta/info.json`` is ``info``) unless it is whole."""
    root = Path(root)
    features = info.get("features")
    if not isinstance(features, dict):
        raise InputFileError(root / "meta/info.json", "no features listed")
    data = sorted((root / "data").rglob("*.parquet"))
    if not data:
        raise InputFileError(root / "data", "no data files (*.parquet)")
    frames = 0
    expected = {k for k, v in features.items() if isinstance(v, dict) and v.get("dtype") != VIDEO}
    for path in data:
        table = _open(path)
        frames += table.num_rows
        columns = set(table.column_names)
        if columns != expected:
            missing, extra = sorted(expected - columns), sorted(columns - expected)
            raise InputFileError(
                path,
                "columns differ from meta/info.json's features "
                f"(missing: {', '.join(missing) or 'none'}; extra: {', '.join(extra) or 'none'})",
            )
    total = info.get("total_frames")
    if isinstance(total, int) and frames != total:
        raise InputFileError(root / "data", f"{frames} frames, meta/info.json says {total}")
    keys = sorted(k for k, v in features.items() if isinstance(v, dict) and v.get("dtype") == VIDEO)
    episode_files = sorted((root / "meta" / "episodes").rglob("*.parquet"))
    if not episode_files:
        raise InputFileError(root / "meta/episodes", "no episode index (*.parquet)")
    import pyarrow as pa

    episodes = pa.concat_tables([_open(p) for p in episode_files], promote_options="default")
    count = info.get("total_episodes")
    if isinstance(count, int) and episodes.num_rows != count:
        problem = f"{episodes.num_rows} episodes, meta/info.json says {count}"
        raise InputFileError(root / "meta/episodes", problem)
    for path in _video_paths(root, info, episodes, keys):
        if not path.is_file():
            raise InputFileError(path, "missing: a video the episode index names")
    for path in (root / "meta").glob("*.parquet"):
        _open(path)
