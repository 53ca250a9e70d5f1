"""Record a person's episodes: the scripted demo's topics plus ``/operator/device``.

A kept episode is finished and renamed; a discarded one is closed and its ``.partial``
removed, so it leaves nothing; Ctrl-C leaves the ``.partial`` as ``vtb record`` does.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from mcap.well_known import MessageEncoding, SchemaEncoding

from recorder.clock import log_time_ns
from recorder.metadata import EpisodeHeader
from recorder.record import InterventionCount, episode_id, header_for, outcome_of, scene_of
from recorder.writer import EpisodeWriter
from teleop.devices.replay import DEVICE_TOPIC, TimedInput
from teleop.devices.sink import EpisodeSink

if TYPE_CHECKING:
    from teleop.devices.hand_drive import HandDriveSource
    from teleop.sample import Sample
    from teleop.session import Episode

DEVICE_SCHEMA_NAME = "vtb_device_input"
DEVICE_JSON_SCHEMA = (
    '{"type": "object", "properties": {"t": {"type": "number"}, '
    '"velocity": {"type": "array", "items": {"type": "number"}}, '
    '"grip": {"type": "number"}, "events": {"type": "array", "items": {"type": "string"}}}}'
)


class PersonEpisodeWriter(EpisodeWriter):
    """An episode writer with the person's device input as one more JSON channel."""

    def __init__(self, path: Path, header: EpisodeHeader, **kwargs: object) -> None:
        super().__init__(path, header, **kwargs)  # type: ignore[arg-type]
        schema = self._mcap.register_schema(
            DEVICE_SCHEMA_NAME, SchemaEncoding.JSONSchema, DEVICE_JSON_SCHEMA.encode()
        )
        self._channels[DEVICE_TOPIC] = self._mcap.register_channel(  # type: ignore[index]
            topic=DEVICE_TOPIC, message_encoding=MessageEncoding.JSON, schema_id=schema
        )

    def device(self, record: TimedInput) -> None:
        """One device poll at its simulated time."""
        payload = json.dumps({"t": record.t, **record.input.to_record()}).encode()
        log_time = log_time_ns(self.header.start_time_ns, record.t)
        self._add(DEVICE_TOPIC, payload, log_time)  # type: ignore[arg-type]

    def discard(self) -> None:
        """Close and remove the partial file: a discarded episode leaves nothing."""
        self.abort()
        self.partial.unlink(missing_ok=True)


def person_header(episode: Episode, operator: dict[str, str]) -> EpisodeHeader:
    return replace(header_for(episode), operator=dict(operator))


class RecordingSink(EpisodeSink):
    """Writes each episode into ``out`` as ``TASK_SEED.mcap``."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.kept: list[Path] = []
        self._writer: PersonEpisodeWriter | None = None
        self._count = InterventionCount()
        self._reflexed = False
        self._episode: Episode | None = None

    def path_for(self, task: str, seed: int) -> Path:
        return self.out / f"{episode_id(task, seed)}.mcap"

    def begin(self, episode: Episode, source: HandDriveSource) -> None:
        device = source.device
        operator = {"device": device.name, "mapping": json.dumps(device.mapping())}
        self.out.mkdir(parents=True, exist_ok=True)
        path = self.path_for(episode.task.name, episode.seed)
        self._writer = PersonEpisodeWriter(
            path, person_header(episode, operator), scene=scene_of(episode)
        )
        self._count, self._reflexed, self._episode = InterventionCount(), False, episode

    def sample(self, sample: Sample, inputs: list[TimedInput]) -> None:
        writer = self._writer
        assert writer is not None and self._episode is not None
        writer.write(sample)
        for record in inputs:
            writer.device(record)
        self._count.add(sample)
        event = self._episode.follower.reflex.event
        if event is not None and not self._reflexed:
            writer.event(event.time, "safety_reflex", event.reason)
            self._reflexed = True

    def end(self, episode: Episode, keep: bool) -> None:
        writer, self._writer = self._writer, None
        assert writer is not None and episode.result is not None
        if keep:
            self.kept.append(writer.finish(outcome_of(episode.result, self._count)))
        else:
            writer.discard()

    def interrupt(self, episode: Episode) -> None:
        if self._writer is not None:
            self._writer.abort()
            self._writer = None
