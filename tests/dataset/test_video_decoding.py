"""Video decoding: no vtb command prints torchcodec's loading traceback; both decoders agree."""

import subprocess
import sys
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).parents[2]
QUIET_SCRIPT = """
import sys
from dataset.lerobot_root import open_dataset
import dataset.cli, dataset.export, dataset.residuals.build
ds = open_dataset(sys.argv[1])
print(tuple(ds[3]["observation.images.left"].shape))
"""


def _stderr(args: list[str]) -> str:
    done = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stderr


def test_no_traceback_on_import_help_or_decoding(exported) -> None:
    for err in (
        _stderr([sys.executable, "-m", "vtb.cli", "export", "--help"]),
        _stderr([sys.executable, "-m", "vtb.cli", "residuals", "--help"]),
        _stderr([sys.executable, "-c", QUIET_SCRIPT, str(exported)]),
    ):
        assert "Traceback" not in err and "torchcodec" not in err, err


def _torchcodec_loads() -> bool:
    try:
        import torchcodec  # noqa: F401
    except (ImportError, OSError, RuntimeError):
        return False
    return True


@pytest.mark.skipif(
    not _torchcodec_loads(), reason="system FFmpeg libraries missing (.ci/run installs them)"
)
def test_torchcodec_and_pyav_decode_the_same_frames(exported) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from lerobot.datasets.streaming_dataset import StreamingLeRobotDataset

    by = {
        b: LeRobotDataset("local/vtb", root=exported, video_backend=b)
        for b in ("pyav", "torchcodec")
    }
    for i in (0, 17, len(by["pyav"]) - 1):
        for key in ("observation.images.left", "observation.images.wrist"):
            assert torch.equal(by["pyav"][i][key], by["torchcodec"][i][key]), (i, key)
    first = next(iter(StreamingLeRobotDataset("local/vtb", root=exported)))
    assert first["observation.images.wrist"].shape == (3, 48, 64)
