"""Simulated bilateral teleoperation of a Franka Panda in MuJoCo.

Importing it first sets the headless environment (EGL, llvmpipe threads, torch's OpenMP
wait policy) before mujoco or torch loads: see :mod:`core`.
"""

import core  # noqa: F401
