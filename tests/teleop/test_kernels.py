"""``teleop.kernels`` knows every compiled kernel of the loop, so the first run can compile them
ahead of the episode (and say so) instead of in its first seconds."""

from __future__ import annotations

from pathlib import Path

from teleop.kernels import KERNEL_MODULES, dispatchers

ROOT = Path(__file__).resolve().parents[2]


def test_every_module_with_a_kernel_is_listed() -> None:
    with_kernels = {
        ".".join(path.relative_to(ROOT).with_suffix("").parts)
        for path in (ROOT / "teleop").rglob("*.py")
        if "@njit" in path.read_text()
    }
    assert with_kernels == set(KERNEL_MODULES)


def test_the_kernels_are_found() -> None:
    names = {d.py_func.__name__ for d in dispatchers()}
    assert {"_control_step", "dynamics_terms", "hand_spring_wrench", "_sum_wrenches"} <= names
