"""Discrete markers of an episode: phase changes, contact on/off, loose and strict reached,
and under shared control the start and end of each intervention."""

from __future__ import annotations

from dataclasses import dataclass

from recorder.recorded_episode import RecordedEpisode


@dataclass(frozen=True)
class Marker:
    time: float
    """s since the episode start."""
    text: str
    level: str
    """Rerun text-log level: INFO, WARN or ERROR."""


def episode_markers(episode: RecordedEpisode) -> list[Marker]:
    """The markers in time order."""
    out: list[Marker] = []
    previous_phase = None
    for i, t in enumerate(episode.time):
        t = float(t)
        if episode.phase[i] != previous_phase:
            out.append(Marker(t, f"phase: {episode.phase[i]}", "INFO"))
            previous_phase = episode.phase[i]
        if i == 0:
            continue
        if episode.contact[i] != episode.contact[i - 1]:
            out.append(Marker(t, "contact" if episode.contact[i] else "contact lost", "INFO"))
        if episode.loose[i] and not episode.loose[i - 1]:
            out.append(Marker(t, "loose criterion met", "WARN"))
        if episode.strict[i] and not episode.strict[i - 1]:
            out.append(Marker(t, "strict criterion met", "WARN"))
        flags = episode.intervening
        if flags is not None and flags[i] != flags[i - 1]:
            out.append(
                Marker(t, "operator intervenes" if flags[i] else "operator hands back", "WARN")
            )
    for event in episode.events:
        out.append(Marker(event.time, f"{event.kind}: {event.reason}", "ERROR"))
    return sorted(out, key=lambda m: m.time)
