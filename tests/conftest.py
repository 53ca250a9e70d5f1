"""Shared fixtures. ``teleop`` is imported first so MuJoCo renders headless through EGL."""

import teleop  # noqa: F401
