"""Shared fixtures. ``teleop`` is imported first so MuJoCo renders headless through EGL."""

import teleop  # noqa: F401
from tests.fixtures_data import exported, exported_plug, recordings  # noqa: F401
