"""The ``episode_start`` and ``episode`` metadata records, as typed objects.

MCAP metadata maps strings to strings; structured values are stored as JSON text.
"""

from __future__ import annotations

import functools
import json
import platform
from dataclasses import asdict, dataclass, field
from importlib import metadata as importlib_metadata
from typing import Any

START_RECORD = "episode_start"
"""Written when recording starts, so a damaged file still says what it holds."""
FINAL_RECORD = "episode"
"""Written when the episode ends; a file without it is incomplete."""
LABELLER = "labeller"
"""Key of ``EpisodeHeader.policy`` naming who labelled a policy's rollout in shadow."""


def software_versions() -> dict[str, str]:
    """Versions of the packages that shape a recording."""
    return dict(_versions())


@functools.cache
def _versions() -> tuple[tuple[str, str], ...]:
    # Once a process: each metadata lookup scans the environment (about 8 ms for all six, a
    # cost every recorded episode and evaluation trial paid).
    versions = [("python", platform.python_version())]
    for name in ("vt-bridge-studio", "mujoco", "pin", "mcap", "mcap-ros2-support", "numpy"):
        try:
            versions.append((name, importlib_metadata.version(name)))
        except importlib_metadata.PackageNotFoundError:
            versions.append((name, "unknown"))
    return tuple(versions)


@dataclass(frozen=True)
class EpisodeHeader:
    """What is known when an episode starts."""

    episode_id: str
    """``{task}_{seed:06d}``: identifies the recording across exports."""
    task: str
    instruction: str
    seed: int
    visible: dict[str, float]
    hidden: dict[str, float]
    """Hidden contact parameters: for analysis only, never for a policy."""
    config: dict[str, Any]
    """The teleop configuration tree as plain data."""
    versions: dict[str, str]
    source: str
    """What drove the follower: ``teleop`` or a policy's name."""
    start_time_ns: int = 0
    """UTC ns at simulation time 0: every log time is this plus the simulation time (see
    :mod:`recorder.clock`); 0 in files recorded before the stamping existed."""
    policy: dict[str, str] = field(default_factory=dict)
    """The policy that drove (``backbone``: its id, ``adapter``: the run folder or empty,
    ``correct``: "true" when the operator could intervene, ``labeller``: ``operator`` when it
    labelled the rollout in shadow); empty for teleoperation."""
    disturbance: str = ""
    """The ``--disturb`` SPEC of a disturbed demonstration (``approach:0.0075``), else empty."""
    operator: dict[str, str] = field(default_factory=dict)
    """A person at the leader: ``device`` (keyboard, gamepad, ...) and ``mapping`` (JSON of
    what each input did); empty for the scripted operator."""

    def to_record(self) -> dict[str, str]:
        out = {k: v if isinstance(v, str) else json.dumps(v) for k, v in asdict(self).items()}
        out["seed"] = str(self.seed)
        out["start_time_ns"] = str(self.start_time_ns)
        if not self.policy:
            del out["policy"]  # teleoperation records stay as they were
        if not self.disturbance:
            del out["disturbance"]
        if not self.operator:
            del out["operator"]
        return out

    @staticmethod
    def from_record(data: dict[str, str]) -> EpisodeHeader:
        return EpisodeHeader(
            episode_id=data["episode_id"],
            task=data["task"],
            instruction=data["instruction"],
            seed=int(data["seed"]),
            visible=json.loads(data["visible"]),
            hidden=json.loads(data["hidden"]),
            config=json.loads(data["config"]),
            versions=json.loads(data["versions"]),
            source=data.get("source", "teleop"),
            start_time_ns=int(data.get("start_time_ns", "0")),
            policy=json.loads(data.get("policy", "{}")),
            disturbance=data.get("disturbance", ""),
            operator=json.loads(data.get("operator", "{}")),
        )


@dataclass(frozen=True)
class EpisodeOutcome:
    """What is known when an episode ends."""

    success_strict: bool
    success_loose: bool
    duration: float
    """s of simulated time."""
    peak_force: float
    """N."""
    finished: bool
    """The command source finished before the time limit."""
    reflex: str
    """Reason of the safety reflex, empty if it never tripped."""
    interventions: int | None = None
    """Shared control: how many times the operator stepped in; None otherwise."""
    intervened_fraction: float | None = None
    """Shared control: fraction of the samples during which the operator corrected."""

    def to_record(self) -> dict[str, str]:
        out = {
            "success_strict": json.dumps(self.success_strict),
            "success_loose": json.dumps(self.success_loose),
            "duration": repr(self.duration),
            "peak_force": repr(self.peak_force),
            "finished": json.dumps(self.finished),
            "reflex": self.reflex,
        }
        if self.interventions is not None:
            out["interventions"] = str(self.interventions)
            out["intervened_fraction"] = repr(self.intervened_fraction)
        return out

    @staticmethod
    def from_record(data: dict[str, str]) -> EpisodeOutcome:
        return EpisodeOutcome(
            success_strict=json.loads(data["success_strict"]),
            success_loose=json.loads(data["success_loose"]),
            duration=float(data["duration"]),
            peak_force=float(data["peak_force"]),
            finished=json.loads(data["finished"]),
            reflex=data.get("reflex", ""),
            interventions=int(data["interventions"]) if "interventions" in data else None,
            intervened_fraction=(
                float(data["intervened_fraction"]) if "intervened_fraction" in data else None
            ),
        )
