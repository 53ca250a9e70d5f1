"""Export recordings to LeRobot datasets, and build residual-target datasets for the adapter."""

import os

# Offline by default: the export never talks to the hub.
os.environ.setdefault("HF_HUB_OFFLINE", "1")
