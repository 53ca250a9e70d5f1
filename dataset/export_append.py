"""What recordings appended to an existing export must share with it, checked before any
work: the layout of ``observation.state``, and a column for everything the new episodes hold
(the disturbance, the shared-control columns), which the append would otherwise drop."""

from __future__ import annotations

import json
from pathlib import Path

from core.errors import ConfigError, InputFileError
from dataset.features import DISTURBANCE, POLICY_COMMAND, SHARED_KEYS, STATE
from dataset.force_state import FORCE_STATE_NAMES


def stored_features(root: Path) -> dict[str, dict]:
    """The features of an existing dataset's ``meta/info.json``."""
    path = root / "meta/info.json"
    try:
        features = json.loads(path.read_text())["features"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputFileError(path, f"no features ({exc})") from None
    if not isinstance(features, dict):
        raise InputFileError(path, "features is not an object")
    return features


def require_state_layout(root: Path, features: dict[str, dict], names: tuple[str, ...]) -> None:
    """The appended episodes lay out ``observation.state`` as the dataset does."""
    try:
        stored = tuple(features[STATE]["names"])
    except (KeyError, TypeError) as exc:
        raise InputFileError(
            root / "meta/info.json", f"no observation.state names ({exc})"
        ) from None
    if stored != names:
        flag = "with" if stored == FORCE_STATE_NAMES else "without"
        raise ConfigError(
            f"{root} holds observation.state of {len(stored)} dims ({flag} force): "
            f"append {flag} --state-with-force"
        )


def require_columns(
    root: Path, features: dict[str, dict], disturbed: set[Path], shared: set[Path]
) -> None:
    """Every column the appended episodes hold is one the dataset has: a disturbed
    demonstration needs ``disturbance``, a policy rollout (shared control, shadow labels)
    ``policy_command`` and ``intervening``."""
    if disturbed and DISTURBANCE not in features:
        raise ConfigError(
            f"{min(disturbed)}: a disturbed demonstration, and {root} has no {DISTURBANCE} "
            f"column ({len(disturbed)} such files): export them into a new dataset"
        )
    if shared and POLICY_COMMAND not in features:
        raise ConfigError(
            f"{min(shared)}: a policy rollout, and {root} has no {', '.join(SHARED_KEYS)} "
            f"columns, which the append would drop ({len(shared)} such files): export them "
            "into a new dataset"
        )
