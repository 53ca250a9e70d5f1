"""Read whatever an MCAP file holds, complete or damaged, record by record."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from mcap.exceptions import InvalidMagic, McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from core.errors import InputFileError

MAX_RECORD = 256 * 1024 * 1024
"""Bytes; a longer record length is garbage (a cut or corrupt file), not data."""


class _Reader(StreamReader):
    """mcap's stream reader, leaving the message index records (one per channel and chunk)
    unparsed: nothing here uses them, and mcap parses their entries one by one in Python, about
    a fifth of reading a file's records. Their bytes still go through the data section's CRC.
    ``_read_record`` is mcap's own (pinned in pyproject.toml); were it renamed, the indexes
    would be parsed again, nothing worse."""

    def _read_record(self, opcode: int, length: int):
        if opcode == Opcode.MESSAGE_INDEX:
            self._stream.read(length)
            return None
        return super()._read_record(opcode, length)


@dataclass
class McapContents:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    has_footer: bool = False
    damage: str = ""
    """Why reading stopped early; empty for an intact file."""


def read_contents(path: Path) -> McapContents:
    """Every schema, channel, message (from complete chunks) and metadata record.

    An empty file, or one that does not start with the MCAP magic, raises
    :class:`InputFileError`; a cut or corrupt tail is reported in ``damage`` and everything
    before it is returned.
    """
    out = McapContents()
    if path.is_file() and path.stat().st_size == 0:
        raise InputFileError(path, "empty file")
    try:
        with open(path, "rb") as f:
            reader = _Reader(f, record_size_limit=MAX_RECORD, validate_crcs=True)
            try:
                for record in reader.records:
                    if isinstance(record, Message):
                        out.messages.append(record)
                    elif isinstance(record, Channel):
                        out.channels[record.id] = record
                    elif isinstance(record, Schema):
                        out.schemas[record.id] = record
                    elif isinstance(record, Metadata):
                        out.metadata[record.name] = dict(record.metadata)
                    elif isinstance(record, Footer):
                        out.has_footer = True
            except InvalidMagic:
                if not out.has_footer:
                    raise
                out.damage = "bad magic after the footer"
            except (McapError, EOFError, ValueError, OSError, MemoryError) as exc:
                out.damage = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
            except Exception as exc:  # noqa: BLE001 - a corrupt record can fail anywhere
                out.damage = f"corrupt record ({type(exc).__name__})"
    except InvalidMagic:
        raise InputFileError(path, "not an MCAP file (bad magic)") from None
    except FileNotFoundError:
        raise InputFileError(path, "no such file") from None
    except IsADirectoryError:
        raise InputFileError(path, "is a folder, not a file") from None
    return out
