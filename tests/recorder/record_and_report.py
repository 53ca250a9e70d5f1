"""Records one long episode and prints each sample's time, flushed: the SIGKILL test's child."""

import sys
from pathlib import Path

import teleop  # noqa: F401
from recorder.record import record_episode
from teleop.config import CameraConfig, TeleopConfig
from teleop.session import Episode

config = TeleopConfig(camera=CameraConfig(width=64, height=48))
with Episode("clean_whiteboard", 3, config) as episode:
    record_episode(episode, Path(sys.argv[1]), on_sample=lambda t: print(f"{t:.4f}", flush=True))
