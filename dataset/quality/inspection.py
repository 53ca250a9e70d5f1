"""``vtb inspect``'s work: read a folder of recordings or an export, compute every episode's
metrics and flag the outliers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from core.errors import InputFileError, VtbError
from core.partial import PARTIAL_SUFFIX
from dataset.quality.compute import episode_metrics
from dataset.quality.export_signals import from_export, is_export
from dataset.quality.metrics import EpisodeMetrics
from dataset.quality.outliers import DEFAULT_IQR, Flag, flag_outliers, require_iqr
from dataset.quality.recording_signals import from_recording
from dataset.quality.signals import EpisodeSignals
from recorder.reader import episode_files


@dataclass(frozen=True)
class InspectedEpisode:
    metrics: EpisodeMetrics
    flags: tuple[Flag, ...]

    @property
    def flag_names(self) -> tuple[str, ...]:
        return tuple(f.metric for f in self.flags)

    def row(self) -> dict[str, object]:
        """Every metric by name, and ``flags``: what ``--where`` evaluates."""
        return {**self.metrics.as_dict(), "flags": self.flag_names}


@dataclass(frozen=True)
class Inspection:
    episodes: tuple[InspectedEpisode, ...]
    iqr: float
    """The IQR multiplier the flags used."""


def recording_signals(
    inputs: list[str | Path], include_incomplete: bool = False
) -> list[EpisodeSignals]:
    """Every recording under ``inputs``; an unreadable one, or (without
    ``include_incomplete``) an incomplete one, is refused by name."""
    files = episode_files(inputs, require=True)
    partial = [f for f in files if f.name.endswith(PARTIAL_SUFFIX)]
    if partial and not include_incomplete:
        raise InputFileError(
            partial[0], "an unfinished recording (.partial); use --include-incomplete"
        )
    out = []
    for path in files:
        signals = from_recording(path)
        if not signals.complete and not include_incomplete:
            raise InputFileError(
                path, "an incomplete recording (damaged or cut); use --include-incomplete"
            )
        out.append(signals)
    return out


def read_signals(
    inputs: list[str | Path], include_incomplete: bool = False
) -> list[EpisodeSignals]:
    """A single export root, or recordings (files and folders)."""
    exports = [Path(p) for p in inputs if Path(p).is_dir() and is_export(Path(p))]
    if exports:
        if len(inputs) > 1:
            raise VtbError(f"give one export alone, or recordings: got {len(inputs)} inputs")
        return from_export(exports[0])
    return recording_signals(inputs, include_incomplete)


def inspect_signals(signals: list[EpisodeSignals], iqr: float = DEFAULT_IQR) -> Inspection:
    rows = [episode_metrics(s) for s in signals]
    flags = flag_outliers(rows, iqr)
    return Inspection(tuple(InspectedEpisode(r, f) for r, f in zip(rows, flags, strict=True)), iqr)


def inspect_data(
    inputs: list[str | Path], iqr: float = DEFAULT_IQR, include_incomplete: bool = False
) -> Inspection:
    """Metrics and flags of every episode under ``inputs`` (see :func:`read_signals`)."""
    require_iqr(iqr)
    return inspect_signals(read_signals(inputs, include_incomplete), iqr)
