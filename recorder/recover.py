"""Rewrite a damaged recording into a valid MCAP file holding everything that survived."""

from __future__ import annotations

import os
from pathlib import Path

from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from core.errors import InputFileError, OutputExistsError
from recorder.mcap_records import read_contents
from recorder.metadata import FINAL_RECORD
from recorder.writer import LIBRARY

RECOVERY_RECORD = "recovery"


def recover(source: str | Path, target: str | Path) -> tuple[int, str]:
    """Copy schemas, channels, complete messages and metadata of ``source`` into ``target``.

    The result is a valid MCAP with a footer. Unless the source was complete, the final
    ``episode`` record is absent, so readers still treat the recovery as incomplete. Returns
    (messages kept, what was damaged). The target must not exist; it appears only when whole.
    """
    source, target = Path(source), Path(target)
    if target.exists():
        raise OutputExistsError(target)
    contents = read_contents(source)
    if not contents.channels:
        raise InputFileError(source, f"nothing recoverable ({contents.damage or 'no channels'})")
    tmp = target.with_name(target.name + ".tmp")
    try:
        with open(tmp, "xb") as f:
            writer = McapWriter(f, compression=CompressionType.ZSTD)
            writer.start(profile="ros2", library=LIBRARY)
            schema_ids = {0: 0}
            for sid, schema in sorted(contents.schemas.items()):
                schema_ids[sid] = writer.register_schema(schema.name, schema.encoding, schema.data)
            channel_ids = {}
            for cid, ch in sorted(contents.channels.items()):
                channel_ids[cid] = writer.register_channel(
                    ch.topic, ch.message_encoding, schema_ids.get(ch.schema_id, 0), ch.metadata
                )
            for m in contents.messages:
                writer.add_message(
                    channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence
                )
            for name, data in contents.metadata.items():
                writer.add_metadata(name, data)
            if contents.damage or FINAL_RECORD not in contents.metadata:
                writer.add_metadata(
                    RECOVERY_RECORD,
                    {
                        "source": str(source),
                        "messages": str(len(contents.messages)),
                        "damage": contents.damage or "no final episode record",
                    },
                )
            writer.finish()
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return len(contents.messages), contents.damage
