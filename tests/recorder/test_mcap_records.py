"""``read_contents`` skips mcap's message index records unparsed: it still returns every
schema, channel, message and metadata record that mcap's own stream reader yields, in order."""

from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from recorder.mcap_records import read_contents


def test_the_same_records_as_mcaps_own_reader(recordings) -> None:
    path = recordings / "pump_bottle_000001.mcap"
    with open(path, "rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)
    contents = read_contents(path)
    messages = [r for r in records if isinstance(r, Message)]
    assert len(messages) > 1000
    assert [(m.channel_id, m.log_time, m.data) for m in contents.messages] == [
        (m.channel_id, m.log_time, m.data) for m in messages
    ]
    assert contents.channels == {r.id: r for r in records if isinstance(r, Channel)}
    assert contents.schemas == {r.id: r for r in records if isinstance(r, Schema)}
    assert contents.metadata == {r.name: r.metadata for r in records if isinstance(r, Metadata)}
    assert contents.has_footer and not contents.damage
