"""Recordings and an export shared by the dataset and viewer tests."""

from pathlib import Path

import pytest

from dataset.export import export
from teleop.config import CameraConfig, TeleopConfig
from tests.recorder.helpers import record_short

UNTIL_CONTACT = TeleopConfig(max_duration=6.5, camera=CameraConfig(width=64, height=48))
"""Long enough for the pump's contact phase to start (around 4.5 s), still short."""
PLUG_SHORT = TeleopConfig(max_duration=2.0, camera=CameraConfig(width=64, height=48))


@pytest.fixture(scope="session")
def recordings(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("mcaps")
    for seed in (1, 2, 3):
        record_short(folder / f"pump_bottle_{seed:06d}.mcap", seed=seed, config=UNTIL_CONTACT)
    return folder


@pytest.fixture(scope="session")
def exported(recordings, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("ds") / "root"
    export(
        [recordings / "pump_bottle_000001.mcap", recordings / "pump_bottle_000002.mcap"],
        root,
        include_incomplete=True,
        log=lambda line: None,
        progress=False,
    )
    return root


@pytest.fixture(scope="session")
def exported_plug(tmp_path_factory) -> Path:
    """An export of another task (one short insert_plug episode): its scene state differs
    from the pump's."""
    folder = tmp_path_factory.mktemp("plug_mcaps")
    mcap = folder / "insert_plug_000001.mcap"
    record_short(mcap, task="insert_plug", seed=1, config=PLUG_SHORT)
    root = tmp_path_factory.mktemp("plug_ds") / "root"
    export([mcap], root, include_incomplete=True, log=lambda line: None, progress=False)
    return root
