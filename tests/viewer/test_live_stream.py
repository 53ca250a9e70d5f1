"""The live stream of a person's episode: received by a local gRPC server (Rerun's own, saving
what it receives) and saved headless, it holds the blueprint's entities."""

from __future__ import annotations

import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
from rerun.chunk import RrdReader

from teleop.config import CameraConfig, TeleopConfig
from teleop.devices.base import EpisodeEvent
from teleop.devices.person_session import run_person
from tests.teleop.devices.fakes import ScriptedDevice
from viewer.live_stream import LiveMode, LiveView

CONFIG = TeleopConfig(camera=CameraConfig(width=64, height=64), max_duration=1.0)
ENTITIES = (
    "cameras/left",
    "cameras/wrist",
    "force/fz_est",
    "force/fz_true",
    "pose/z_desired",
    "pose/z_executed",
    "pose/z_offset",
    "joints/q",
    "joints/tau_ext",
    "leader/feedback_torque",
    "scene/tool_desired",
    "scene/tool_executed",
    "feedback/force_bar",
    "events",
    "metadata",
)


def _stream(live: LiveView) -> None:
    device = ScriptedDevice([EpisodeEvent.STOP], at=0.4, velocity=(0, 0, -1, 0, 0, 0))
    try:
        run_person("pump_bottle", 0, device, CONFIG, [live])
    finally:
        live.close()


def _entities(rrd: Path) -> set[str]:
    return {chunk.entity_path.lstrip("/") for chunk in RrdReader(rrd).stream()}


def _assert_holds_the_blueprint(rrd: Path) -> None:
    entities = _entities(rrd)
    root = "episodes/pump_bottle_000000"
    missing = [e for e in ENTITIES if f"{root}/{e}" not in entities]
    assert not missing, f"missing {missing} in {sorted(entities)}"


def test_a_saved_live_stream_holds_the_blueprint_entities(tmp_path):
    rrd = tmp_path / "live.rrd"
    live, urls = LiveView.open(LiveMode.NONE, save=rrd)
    assert urls is None
    _stream(live)
    _assert_holds_the_blueprint(rrd)
    assert RrdReader(rrd).blueprints()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.filterwarnings("ignore:RRD file has no footer")  # the CLI's streamed save
def test_a_local_grpc_server_receives_the_stream(tmp_path):
    rerun = shutil.which("rerun")
    if rerun is None:
        pytest.skip("the rerun CLI is not on PATH")
    rrd = tmp_path / "received.rrd"
    port = _free_port()
    server = subprocess.Popen(
        [rerun, "--port", str(port), "--save", str(rrd)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        # A suite started in the background by a non-interactive shell inherits SIGINT
        # ignored (POSIX), and so would the server, which then never stops on the SIGINT
        # below: give it Ctrl-C's default, as a terminal would.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        end = time.monotonic() + 20
        while time.monotonic() < end:  # until the server listens
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.1)
        live, _ = LiveView.open(LiveMode.SPAWN, grpc_port=port)  # attaches: the port is taken
        _stream(live)
        time.sleep(1.0)
    finally:
        server.send_signal(signal.SIGINT)
        server.wait(timeout=20)
    _assert_holds_the_blueprint(rrd)
