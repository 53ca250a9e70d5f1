"""``vtb view --dataset``: every scalar column of a LeRobot episode, read back from the .rrd."""

import numpy as np
from rerun.chunk import RrdReader

from vtb.cli import main

from .test_viewer import _columns


def test_dataset_view_logs_every_scalar_column(exported, tmp_path, capsys) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    out = tmp_path / "ds.rrd"
    assert main(["view", "--dataset", str(exported), "--episode", "1", "--save", str(out)]) == 0
    ds = LeRobotDataset("local/vtb", root=exported, video_backend="pyav")
    b = ds.meta.episodes[1]
    rows = ds.hf_dataset.select(range(b["dataset_from_index"], b["dataset_to_index"]))
    rows = rows.with_format("numpy")
    cols = _columns(out)
    base = "/dataset/episode_000001"
    for key in (
        "observation.state",
        "observation.environment_state",
        "observation.wrench",
        "observation.effort",
        "observation.ee_pose",
        "action",
        "ee_pose_desired",
        "capture_time",
    ):
        logged = np.array(cols[f"{base}/{key}"]["Scalars:scalars"], dtype=float)
        assert np.allclose(logged, np.asarray(rows[key], dtype=float).reshape(len(logged), -1))
    assert len(cols[f"{base}/observation.images.wrist"]["EncodedImage:blob"]) == len(rows)
    assert RrdReader(out).blueprints()
    assert (
        main(
            [
                "view",
                "--dataset",
                str(exported),
                "--episode",
                "9",
                "--save",
                str(tmp_path / "x.rrd"),
            ]
        )
        == 2
    )
    assert "--episode must be in 0..1" in capsys.readouterr().err
