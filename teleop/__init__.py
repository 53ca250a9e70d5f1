"""Simulated bilateral teleoperation of a Franka Panda in MuJoCo.

Headless rendering needs an OpenGL backend before ``mujoco`` is imported; EGL works on
machines without a display (Mesa llvmpipe), so it is the default unless the user chose one.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
