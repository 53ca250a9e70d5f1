"""The proprioceptive state with force: joints, estimated wrench and external joint torques.

lerobot policies read proprioception from ``observation.state`` only, so a policy that is to
see force gets it concatenated there. Two layouts exist, told apart by their names:

- plain (8): ``panda_joint1..7``, ``gripper`` (the export's ``observation.state``);
- with force (21): the plain state, then ``wrench_fx..wrench_tz`` (N, Nm, Franka sign, base
  frame) and ``tau_ext_panda_joint1..7`` (Nm), the export's ``observation.wrench`` and
  ``observation.effort``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from core.errors import ConfigError
from dataset.features import EFFORT, STATE, STATE_NAMES, WRENCH, WRENCH_NAMES
from teleop.robot.panda_model import ARM_JOINTS

PLAIN_STATE_NAMES: tuple[str, ...] = tuple(STATE_NAMES)
FORCE_STATE_NAMES: tuple[str, ...] = (
    *STATE_NAMES,
    *(f"wrench_{n}" for n in WRENCH_NAMES),
    *(f"tau_ext_{j}" for j in ARM_JOINTS),
)
FORCE_PARTS = (STATE, WRENCH, EFFORT)
"""The exported features concatenated, in this order, into the state with force."""


def state_layout(names: Sequence[str] | None, size: int) -> tuple[str, ...]:
    """The layout of a state of ``size`` dims: by its names when known, else by its size."""
    if names is not None:
        names = tuple(names)
        if names not in (PLAIN_STATE_NAMES, FORCE_STATE_NAMES):
            raise ConfigError(f"observation.state with unknown names {list(names)}")
        if len(names) != size:
            raise ConfigError(f"observation.state has {size} dims but {len(names)} names")
        return names
    for layout in (PLAIN_STATE_NAMES, FORCE_STATE_NAMES):
        if size == len(layout):
            return layout
    raise ConfigError(
        f"observation.state of {size} dims: expected {len(PLAIN_STATE_NAMES)} (joints) or "
        f"{len(FORCE_STATE_NAMES)} (joints, wrench, external torques)"
    )


def reads_force(layout: Sequence[str]) -> bool:
    return tuple(layout) == FORCE_STATE_NAMES


def state_with_force(state: np.ndarray, wrench: np.ndarray, effort: np.ndarray) -> np.ndarray:
    """(..., 8) joint state, (..., 6) wrench, (..., 7) external torques -> (..., 21)."""
    return np.concatenate([state, wrench, effort], axis=-1)


def stats_with_force(stats: dict[str, dict]) -> dict:
    """LeRobot feature statistics of the state with force, from those of its three parts:
    per-dimension entries (mean, std, min, max, quantiles) are concatenated, others kept."""
    parts = [stats[k] for k in FORCE_PARTS]
    out = {}
    for name, value in parts[0].items():
        arrays = [np.asarray(p[name]) for p in parts]
        if all(a.ndim == 1 for a in arrays) and arrays[0].shape[0] == len(STATE_NAMES):
            out[name] = np.concatenate(arrays)
        else:
            out[name] = value
    return out
