"""The lowest layer of VT-Bridge Studio: errors, run files, executors; it imports no other
project package.

It also sets the process environment before any heavy library loads. Headless rendering needs
an OpenGL backend before ``mujoco`` is imported; EGL works on machines without a display (Mesa
llvmpipe), so it is the default unless the user chose one. llvmpipe's worker threads cost more
than they give on 224x224 frames and slow the 1 kHz loop beside them (measured: 4.1 s against
2.8 s for one pump episode), so rendering stays on the calling thread unless ``LP_NUM_THREADS``
is set. Torch's OpenMP threads sleep at their barriers instead of spinning (``OMP_WAIT_POLICY``,
read when torch loads): spinning, a training beside other busy processes ran about 7x slower
(README, "Torch threads").
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "0")
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
