"""An episode file's chosen channels, validated and aligned on its 30 Hz grid.

:func:`read_channels` is the one reading path: :func:`recorder.reader.read_episode` is it with
every topic, and a tool that needs a few topics (``vtb inspect``) asks for those only. Whatever
is chosen, the whole file is checked the same way (:mod:`recorder.episode_checks`): required
channels and schemas, every channel's log times, every per-sample channel on every sample. Only
decoding is selective: a message of a topic not chosen keeps its log time and its payload is
never decoded, which is where a read's time goes (CDR in Python). So a NaN or a corrupt payload
is found in the chosen topics only.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from mcap_ros2.decoder import DecoderFactory

from core.errors import InputFileError
from core.gc_pause import gc_paused
from core.partial import PARTIAL_SUFFIX
from recorder.episode_checks import Timeline, check_channels, sample_grid, sample_indices
from recorder.mcap_records import McapContents, read_contents
from recorder.metadata import FINAL_RECORD, START_RECORD, EpisodeHeader, EpisodeOutcome
from recorder.recorded_episode import RecordedEvent
from recorder.ros2_types import TOPICS, Topic

UNREAD_TOPICS = frozenset(
    {Topic.ROBOT_DESCRIPTION, Topic.TF_STATIC, Topic.TF, Topic.LEFT_INFO, Topic.WRIST_INFO}
)
"""For other tools (Foxglove, Rerun, ROS 2): their log times are checked; never decoded, even
when chosen, nor checked sample by sample."""
IMAGE_TOPICS = frozenset({Topic.LEFT_IMAGE, Topic.WRIST_IMAGE})
"""Checked sample by sample only when chosen (their payloads are what a read without images
leaves out)."""

JointField = Literal["position", "velocity", "effort"]
ProgressFlag = Literal["contact", "loose", "strict", "intervening"]


@dataclass(frozen=True)
class AlignedChannels:
    """N samples of the chosen topics; arrays come out (N, width) and are checked for NaN."""

    path: Path
    complete: bool
    """The file finished normally (final metadata and footer); False for damaged files."""
    header: EpisodeHeader | None
    outcome: EpisodeOutcome | None
    time: np.ndarray
    """s (N,) of simulation time from the episode start."""
    events: tuple[RecordedEvent, ...]
    """Always read (a few JSON records): not a topic to choose."""
    topics: frozenset[Topic]
    """What was chosen; a chosen topic the file lacks is not :meth:`has`."""
    messages: Mapping[Topic, list[object]]
    """Decoded messages, one per sample, of each chosen per-sample topic the file holds."""

    def __len__(self) -> int:
        return len(self.time)

    def has(self, topic: Topic) -> bool:
        return topic in self.messages

    def rows(self, topic: Topic) -> list[object]:
        if topic not in self.topics:
            raise LookupError(f"{topic.value} was not chosen when {self.path} was read")
        if topic not in self.messages:
            raise LookupError(f"{self.path} has no {topic.value}; ask has() first")
        return self.messages[topic]

    def array(self, topic: Topic, rows: list[list[float]], width: int) -> np.ndarray:
        """``rows`` of ``topic`` as (N, ``width``) floats; a wrong width or a NaN is refused."""
        try:
            out = np.array(rows, dtype=float).reshape(len(rows), width)
        except ValueError:
            raise InputFileError(
                self.path, f"{topic.value}: expected {width} values per sample"
            ) from None
        bad = ~np.isfinite(out)
        if bad.any():
            k = int(np.argmax(bad.any(axis=1)))
            raise InputFileError(self.path, f"NaN or infinite value in {topic.value} at sample {k}")
        return out

    def joints(self, topic: Topic, field: JointField, width: int) -> np.ndarray:
        """A JointState topic's ``position``, ``velocity`` or ``effort``."""
        return self.array(topic, [list(getattr(m, field)) for m in self.rows(topic)], width)

    def wrench(self, topic: Topic) -> np.ndarray:
        """(N, 6): force x y z, torque x y z."""
        rows = [
            (f.x, f.y, f.z, t.x, t.y, t.z)
            for f, t in ((m.wrench.force, m.wrench.torque) for m in self.rows(topic))
        ]
        return self.array(topic, rows, 6)

    def pose(self, topic: Topic) -> np.ndarray:
        """(N, 7): x y z, then qx qy qz qw."""
        rows = [
            (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
            for p, o in ((m.pose.position, m.pose.orientation) for m in self.rows(topic))
        ]
        return self.array(topic, rows, 7)

    def vector(self, topic: Topic) -> np.ndarray:
        """(N, 3) of a Vector3Stamped topic."""
        return self.array(
            topic, [(m.vector.x, m.vector.y, m.vector.z) for m in self.rows(topic)], 3
        )

    def phases(self) -> list[str]:
        return [str(p.get("phase", "")) for p in self.rows(Topic.PROGRESS)]

    def flags(self, key: ProgressFlag) -> np.ndarray:
        """(N,) bool from ``/task/progress``; False where a sample does not say."""
        return np.array([bool(p.get(key)) for p in self.rows(Topic.PROGRESS)], dtype=bool)

    def cue(self) -> np.ndarray:
        """(N,) the visible completion 0..1."""
        return np.array([float(p.get("cue", 0.0)) for p in self.rows(Topic.PROGRESS)])


def _decode(path: Path, contents: McapContents, chosen: frozenset[str]) -> dict[str, Timeline]:
    """Every topic's log times; payloads decoded for the ``chosen`` topics only."""
    factory = DecoderFactory()
    decoders = {}
    times: dict[str, list[int]] = {}
    payloads: dict[str, list[object]] = {}
    for message in contents.messages:
        channel = contents.channels.get(message.channel_id)
        if channel is None:
            raise InputFileError(path, f"message on unknown channel id {message.channel_id}")
        topic = channel.topic
        times.setdefault(topic, []).append(message.log_time)
        if topic not in chosen:
            continue
        if channel.message_encoding == "json":
            try:
                payloads.setdefault(topic, []).append(json.loads(message.data))
            except ValueError:
                raise InputFileError(path, f"bad JSON on {topic}") from None
            continue
        decoder = decoders.get(channel.id)
        if decoder is None:
            decoder = factory.decoder_for(
                channel.message_encoding, contents.schemas.get(channel.schema_id)
            )
            if decoder is None:
                raise InputFileError(path, f"no decoder for {topic}")
            decoders[channel.id] = decoder
        try:
            payloads.setdefault(topic, []).append(decoder(message.data))
        except Exception:  # noqa: BLE001 - a corrupt payload can fail in any way
            raise InputFileError(path, f"undecodable message on {topic}") from None
    return {
        topic: Timeline(
            np.array(ts, dtype=np.int64), payloads.get(topic) if topic in chosen else None
        )
        for topic, ts in times.items()
    }


def _origin(path: Path, record: dict[str, str] | None) -> int:
    """Log time (ns) of simulation time 0: the header's ``start_time_ns``; 0 in older files."""
    try:
        return int((record or {}).get("start_time_ns", "0"))
    except ValueError:
        raise InputFileError(path, "bad episode metadata (start_time_ns)") from None


def read_channels(path: str | Path, topics: Iterable[Topic]) -> AlignedChannels:
    """Open, validate and align one episode file (``*.mcap`` or ``*.mcap.partial``, complete or
    damaged), decoding the payloads of ``topics`` only; InputFileError names the file and the
    problem."""
    with gc_paused():
        return _read(Path(path), frozenset(topics))


def _read(path: Path, chosen: frozenset[Topic]) -> AlignedChannels:
    contents = read_contents(path)
    start = contents.metadata.get(START_RECORD)
    final = contents.metadata.get(FINAL_RECORD)
    complete = (
        bool(final)
        and final.get("complete") == "true"
        and contents.has_footer
        and not contents.damage
        and not path.name.endswith(PARTIAL_SUFFIX)
    )
    check_channels(path, contents)
    decoded = (chosen - UNREAD_TOPICS) | {Topic.EVENTS}
    timelines = _decode(path, contents, frozenset(t.value for t in decoded))
    origin = _origin(path, final or start)
    grid = sample_grid(path, timelines, complete, origin)
    messages: dict[Topic, list[object]] = {}
    for spec in TOPICS:
        line = timelines.get(spec.topic.value)
        skipped = spec.topic in UNREAD_TOPICS or (
            spec.topic in IMAGE_TOPICS and spec.topic not in chosen
        )
        if line is None or not spec.per_sample or skipped:
            continue
        k = sample_indices(path, spec.topic.value, line, grid, origin)
        if line.payloads is not None:
            messages[spec.topic] = [line.payloads[i] for i in k]
    events_line = timelines.get(Topic.EVENTS.value)
    events = tuple(
        RecordedEvent(
            float(e.get("time", (t - origin) / 1e9)),
            str(e.get("kind", "")),
            str(e.get("reason", "")),
        )
        for t, e in (
            zip(events_line.times, events_line.payloads or [], strict=True) if events_line else ()
        )
    )
    try:
        header = EpisodeHeader.from_record(final or start) if (final or start) else None
        outcome = EpisodeOutcome.from_record(final) if complete else None
    except (KeyError, ValueError) as exc:
        raise InputFileError(path, f"bad episode metadata ({exc})") from None
    return AlignedChannels(
        path=path,
        complete=complete,
        header=header,
        outcome=outcome,
        time=(grid - origin) / 1e9,
        events=events,
        topics=chosen,
        messages=messages,
    )
