"""One episode's quality metrics as a typed value, and what each metric is (name, unit)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from dataset.quality.signals import SourceKind


@dataclass(frozen=True)
class EpisodeMetrics:
    """Per-episode metrics; times in s from the episode start, forces in N (estimated, pushing
    down positive). None: the source does not hold what the metric needs."""

    episode_id: str
    source: SourceKind
    file: str
    index: int | None
    """Episode index in an export; None for a recording."""
    task: str | None
    operator: str
    disturbance: str | None
    """The ``--disturb`` SPEC, "" undisturbed, None unknown (an export stores no SPEC)."""
    complete: bool | None
    strict: bool | None
    loose: bool | None
    duration: float
    first_contact: float | None
    contact_time: float
    peak_force: float
    required_force: float | None
    required_note: str
    """Why ``required_force`` is None; empty when known."""
    overshoot: float | None
    hold_time: float | None
    chatter: float | None
    jerk: float
    hesitations: int
    hesitation_time: float
    reflex_events: int | None
    disturbance_peaks: int | None
    recovery_max: float | None
    recovery_mean: float | None
    peak_offset: float
    peak_offset_time: float

    def as_dict(self) -> dict[str, object]:
        out = asdict(self)
        out["source"] = self.source.value
        return out

    def value(self, name: str) -> object:
        return getattr(self, name)


@dataclass(frozen=True)
class MetricSpec:
    """How a numeric metric reads: its unit and the words for its extremes."""

    name: str
    unit: str
    meaning: str
    high: str = "highest"
    low: str = "lowest"


METRICS: tuple[MetricSpec, ...] = (
    MetricSpec("duration", "s", "length of the episode", "longest", "shortest"),
    MetricSpec(
        "first_contact", "s", "time to first contact (estimated |f| > 3 N)", "latest", "earliest"
    ),
    MetricSpec("contact_time", "s", "time in contact (3 N on, 1.5 N off)", "longest", "shortest"),
    MetricSpec("peak_force", "N", "largest estimated pushing force (-fz)"),
    MetricSpec("overshoot", "N", "peak force above the task's required force (0 if below)"),
    MetricSpec(
        "hold_time",
        "s",
        "time the visible completion stayed at the task's done level",
        "longest",
        "shortest",
    ),
    MetricSpec("chatter", "N", "RMS of the pushing force minus its 0.2 s moving mean, in contact"),
    MetricSpec("jerk", "m/s^3", "RMS third derivative of the commanded tool point"),
    MetricSpec(
        "hesitations", "", "motionless stretches of the command of 0.5 s or more", "most", "fewest"
    ),
    MetricSpec("hesitation_time", "s", "total time of those stretches", "longest", "shortest"),
    MetricSpec(
        "recovery_max",
        "s",
        "longest time from a disturbance peak back within 2 mm",
        "longest",
        "shortest",
    ),
    MetricSpec("peak_offset", "m", "largest |desired - executed| tool height"),
)
"""The numeric metrics, each flagged by the IQR rule."""

SPEC_BY_NAME = {m.name: m for m in METRICS}
FIELDS: tuple[str, ...] = tuple(f.name for f in fields(EpisodeMetrics))
