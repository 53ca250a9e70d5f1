"""The 1 kHz loop's compiled kernels: whether this checkout has them cached, and compiling them.

numba compiles each kernel at its first call and caches it in ``__pycache__`` (``cache=True``),
so the first episode in a fresh checkout (or after a kernel's source changed) pays the compile
once; later processes load the cache. :func:`warm_up` makes that cost visible and separate:
it runs the first steps of a throwaway episode without cameras, which calls every kernel with
the types the loop uses, so the episode that follows runs at its own speed.
"""

from __future__ import annotations

import importlib
import time

import numpy as np

KERNEL_MODULES = (
    "teleop.robot.follower",
    "teleop.robot.impedance",
    "teleop.robot.observer",
    "teleop.robot.rigid_body",
    "teleop.robot.small_linalg",
    "teleop.robot.leader",
    "teleop.robot.ground_truth",
    "teleop.operator.scripted",
)


def dispatchers() -> list:
    """Every numba kernel of the loop (the modules above), in module order."""
    from numba.core.registry import CPUDispatcher

    found = []
    for name in KERNEL_MODULES:
        module = importlib.import_module(name)
        found += [v for v in vars(module).values() if isinstance(v, CPUDispatcher)]
    return found


def cached() -> bool:
    """Whether every kernel has a cache entry that matches its source (so nothing compiles).

    Reads numba's cache index; if that cannot be read, says False (the caller then announces a
    compile that may turn out to be a load)."""
    try:
        return all(d._cache._cache_file._load_index() for d in dispatchers())
    except Exception:  # noqa: BLE001  (numba's cache internals: any failure means "unknown")
        return False


def warm_up(task: str, seed: int = 0) -> float:
    """Compile (or load) every kernel the loop calls; returns the wall seconds it took.

    The first samples of a ``task`` episode without cameras reach all of them but the true
    contact wrench's, which is called here on an empty contact list."""
    from teleop.robot.ground_truth import _sum_wrenches
    from teleop.session import Episode

    start = time.perf_counter()
    with Episode(task, seed=seed, render=False) as episode:
        for n, _ in enumerate(episode.samples()):
            if n >= 3:
                break
    _sum_wrenches(np.zeros((0, 6)), np.zeros((0, 9)), np.zeros((0, 3)), np.zeros(0), np.zeros(3))
    return time.perf_counter() - start
