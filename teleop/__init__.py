"""Simulated bilateral teleoperation of a Franka Panda in MuJoCo.

Headless rendering needs an OpenGL backend before ``mujoco`` is imported; EGL works on
machines without a display (Mesa llvmpipe), so it is the default unless the user chose one.
llvmpipe's worker threads cost more than they give on 224x224 frames and slow the 1 kHz loop
beside them (measured: 4.1 s against 2.8 s for one pump episode), so rendering stays on the
calling thread unless ``LP_NUM_THREADS`` is set.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "0")
