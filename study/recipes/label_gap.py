"""How far shadow labels lie from the policy's command: the tool-point distance, per phase.

A label that winds up (an operator loop integrating an error the follower never answers)
runs tens of centimetres from the robot; a sound one stays within the correction a person
would make. Read from ``/operator/label`` and the recorded command of each rollout.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import InputFileError
from recorder.reader import read_episode
from teleop.robot.panda_model import PandaDynamics
from teleop.tasks.registry import TASKS


@dataclass(frozen=True)
class LabelGap:
    """The distance over one (phase, contact) group of frames, mm."""

    phase: str
    contact: bool
    frames: int
    median_mm: float
    p90_mm: float
    max_mm: float

    @staticmethod
    def of(phase: str, contact: bool, values_mm: Iterable[float]) -> LabelGap:
        v = np.asarray(list(values_mm), dtype=float)
        return LabelGap(
            phase,
            contact,
            len(v),
            float(np.median(v)),
            float(np.percentile(v, 90)),
            float(v.max()),
        )

    def to_dict(self) -> dict[str, float | int]:
        return {
            "frames": self.frames,
            "median_mm": self.median_mm,
            "p90_mm": self.p90_mm,
            "max_mm": self.max_mm,
        }


@dataclass(frozen=True)
class LabelOffset:
    """Where one rollout's labels lie from its commands over one (phase, contact) group: the
    median of each world axis of label minus command at the tool point, mm, and the median
    distance, mm. The direction says what the label asks for (down: press on; up: lift)."""

    file: str
    phase: str
    contact: bool
    frames: int
    median_xyz_mm: tuple[float, float, float]
    median_mm: float


Offsets = dict[tuple[str, bool], list[np.ndarray]]
"""(phase, in contact) -> every frame's label-minus-command tool-point offset, mm, shape (3,)."""


def frame_offsets(path: Path, dynamics: PandaDynamics) -> Offsets:
    """The offsets of one recording. A recording without labels is refused by name."""
    ep = read_episode(path, images=False)
    if ep.label is None:
        raise InputFileError(path, "no /operator/label (not a shadow rollout)")
    fingers = ep.q[0, 7:]
    offsets: Offsets = defaultdict(list)
    for phase, touching, label, command in zip(
        ep.phase, ep.contact, ep.label[:, :7], ep.q_des, strict=True
    ):
        a = dynamics.tool_pose(np.r_[label, fingers])[0]
        b = dynamics.tool_pose(np.r_[command, fingers])[0]
        offsets[(phase, bool(touching))].append(1000.0 * (a - b))
    return offsets


def read_offsets(paths: Iterable[Path], task: str) -> dict[Path, Offsets]:
    """Each recording's offsets, in the order given; each recording is read once."""
    dynamics = PandaDynamics(type(TASKS.create(task)).tool)
    return {Path(path): frame_offsets(path, dynamics) for path in paths}


def pooled_gaps(offsets: dict[Path, Offsets]) -> dict[tuple[str, bool], list[float]]:
    """(phase, in contact) -> every frame's distance, mm, over all the recordings."""
    gaps: dict[tuple[str, bool], list[float]] = defaultdict(list)
    for per_file in offsets.values():
        for key, values in per_file.items():
            gaps[key] += [float(np.linalg.norm(v)) for v in values]
    return gaps


def frame_gaps(paths: Iterable[Path], task: str) -> dict[tuple[str, bool], list[float]]:
    """(phase, in contact) -> every frame's distance, mm, between the tool points of the label
    and of the policy's command. A recording without labels is refused by name."""
    return pooled_gaps(read_offsets(paths, task))


def gap_rows(gaps: dict[tuple[str, bool], list[float]]) -> list[LabelGap]:
    """One row per (phase, in contact), sorted."""
    return [LabelGap.of(p, c, v) for (p, c), v in sorted(gaps.items())]


def offset_rows(offsets: dict[Path, Offsets]) -> list[LabelOffset]:
    """One row per (rollout, phase, in contact), in file order, then sorted by group."""
    rows = []
    for path, per_file in offsets.items():
        for (phase, touching), values in sorted(per_file.items()):
            v = np.asarray(values)
            x, y, z = (float(c) for c in np.median(v, axis=0))
            distance = float(np.median(np.linalg.norm(v, axis=1)))
            rows.append(LabelOffset(path.name, phase, touching, len(v), (x, y, z), distance))
    return rows


def label_gaps(paths: Iterable[Path], task: str) -> list[LabelGap]:
    """One row per (phase, in contact), sorted."""
    return gap_rows(frame_gaps(paths, task))


def label_offsets(paths: Iterable[Path], task: str) -> list[LabelOffset]:
    """One row per (rollout, phase, in contact), in file order, then sorted by group."""
    return offset_rows(read_offsets(paths, task))


def in_contact(paths: Iterable[Path], task: str) -> LabelGap | None:
    """Every frame in contact, whatever the phase; None when no frame touched."""
    values = [x for (_, c), v in frame_gaps(paths, task).items() if c for x in v]
    return LabelGap.of("any", True, values) if values else None


def render_label_gaps(rows: list[LabelGap]) -> str:
    """Markdown: phase, contact, frames, median, p90 and largest distance."""
    lines = [
        "| phase | in contact | frames | median (mm) | p90 (mm) | max (mm) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r.phase} | {'yes' if r.contact else 'no'} | {r.frames} | {r.median_mm:.1f} "
            f"| {r.p90_mm:.1f} | {r.max_mm:.1f} |"
        )
    return "\n".join(lines)


def render_label_offsets(rows: list[LabelOffset]) -> str:
    """Markdown: rollout, phase, contact, frames, median x, y, z offset and distance."""
    lines = [
        "| rollout | phase | in contact | frames | x (mm) | y (mm) | z (mm) | distance (mm) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        x, y, z = r.median_xyz_mm
        lines.append(
            f"| {r.file} | {r.phase} | {'yes' if r.contact else 'no'} | {r.frames} "
            f"| {x:.1f} | {y:.1f} | {z:.1f} | {r.median_mm:.1f} |"
        )
    return "\n".join(lines)
