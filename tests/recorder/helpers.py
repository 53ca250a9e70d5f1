"""Test helpers: short recordings and an MCAP rewriter that damages files on purpose."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from mcap.records import Channel, Message
from mcap.writer import Writer as McapWriter

from recorder.mcap_records import read_contents
from recorder.record import record_episode
from teleop.config import CameraConfig, TeleopConfig
from teleop.sample import Sample
from teleop.session import Episode

SHORT = TeleopConfig(max_duration=2.5, camera=CameraConfig(width=64, height=48))


def record_short(
    path: Path,
    task: str = "pump_bottle",
    seed: int = 0,
    config: TeleopConfig = SHORT,
    disturb: tuple = (),
) -> list[Sample]:
    """Record an episode cut at ``config.max_duration``; returns the samples it wrote."""
    samples: list[Sample] = []
    with Episode(task, seed, config, disturb=disturb) as episode:
        original = episode.samples

        def keep(**kwargs):
            for sample in original(**kwargs):
                samples.append(sample)
                yield sample

        episode.samples = keep  # type: ignore[method-assign]
        record_episode(episode, path)
    return samples


Transform = Callable[[Channel, Message], Message | None]


def rewrite(
    src: Path,
    dst: Path,
    transform: Transform,
    *,
    rename_schema: dict | None = None,
    drop_topics: tuple[str, ...] = (),
    metadata: dict[str, dict[str, str]] | None = None,
) -> None:
    """Copy ``src`` to ``dst`` through ``transform`` (None drops a message); ``metadata``
    updates fields of the named metadata records."""
    contents = read_contents(src)
    with open(dst, "wb") as f:
        w = McapWriter(f)
        w.start(profile="ros2", library="test")
        sids = {}
        for sid, s in contents.schemas.items():
            name = (rename_schema or {}).get(s.name, s.name)
            sids[sid] = w.register_schema(name, s.encoding, s.data)
        cids = {}
        for cid, c in contents.channels.items():
            if c.topic not in drop_topics:
                cids[cid] = w.register_channel(c.topic, c.message_encoding, sids[c.schema_id])
        for m in contents.messages:
            channel = contents.channels[m.channel_id]
            if channel.topic in drop_topics:
                continue
            out = transform(channel, m)
            if out is not None:
                w.add_message(cids[m.channel_id], out.log_time, out.data, out.publish_time)
        for name, data in contents.metadata.items():
            w.add_metadata(name, {**data, **(metadata or {}).get(name, {})})
        w.finish()


def keep_all(channel: Channel, message: Message) -> Message:
    return message


def progress_json(message: Message) -> dict:
    return json.loads(message.data)
