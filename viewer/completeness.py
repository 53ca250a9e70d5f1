"""Whether an episode shown by ``vtb view`` or ``vtb plot`` is a whole one, in one line.

A viewer still shows what survived of a damaged recording (that is its use), but says so: a
plot of a cut episode must not pass for the full interaction.
"""

from __future__ import annotations

from pathlib import Path

from core.errors import InputFileError
from core.partial import PARTIAL_SUFFIX
from recorder.recorded_episode import RecordedEpisode


def incompleteness(episode: RecordedEpisode) -> str:
    """Why ``episode`` is not whole, or '' when it is.

    Incomplete: the file has no final ``episode`` record (a ``.partial``, a cut, or a
    recovered file). Truncated: the recording finished but its teleoperation ran into the time
    limit before the operator was done (``finished`` false and no strict success). A policy's
    trial that times out is a normal failed trial, not a truncated episode.
    """
    end = float(episode.time[-1]) if len(episode) else 0.0
    if not episode.complete:
        why = (
            "its recording never finished (.partial)"
            if episode.path.name.endswith(PARTIAL_SUFFIX)
            else "no final episode record (cut, damaged or recovered)"
        )
        return f"incomplete episode: {why}; showing the {len(episode)} samples up to {end:.2f} s"
    outcome, header = episode.outcome, episode.header
    teleop = header is None or header.source == "teleop"
    if outcome is not None and teleop and not outcome.finished and not outcome.success_strict:
        return (
            f"truncated episode: it hit its time limit at {outcome.duration:.2f} s before the "
            "operator finished"
        )
    return ""


def dataset_episode_incompleteness(root: Path, episode: int) -> str:
    """The same for episode ``episode`` of an export, from ``meta/vtb_sources.json``: '' when
    it came from a complete recording or the dataset does not say."""
    from dataset.sources import read_sources

    try:
        sources = read_sources(root)
    except InputFileError:  # not made by vtb export: nothing to say
        return ""
    entry = next((e for e in sources if e.episode_index == episode), None)
    if entry is None or entry.complete is not False:
        return ""
    return f"incomplete episode: exported from an unfinished recording ({entry.file})"
