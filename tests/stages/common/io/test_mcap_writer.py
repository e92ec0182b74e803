"""The fast MCAP writer writes exactly the bytes of ``mcap.writer.Writer`` (the episode format's options)."""

from __future__ import annotations

import io

from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from stages.common.io.mcap_writer import McapWriter

#: (channel index, log time, payload, sequence)
Messages = list[tuple[int, int, bytes, int]]


def _write(writer: Writer | McapWriter, messages: Messages, topics: int, metadata: dict[str, str]) -> None:
    writer.start(profile="", library="test/1")
    schema = writer.register_schema("s", "jsonschema", b'{"type":"object"}')
    other = writer.register_schema("t", "jsonschema", b"{}")
    ids = [
        writer.register_channel(f"/topic{n}", "json", schema if n % 2 else other, {"n": str(n)})
        for n in range(topics)
    ]
    records = [(ids[channel % topics], t, data, t + 1, sequence) for channel, t, data, sequence in messages]
    half = len(records) // 2
    for record in records[:half]:
        writer.add_message(*record)
    if isinstance(writer, McapWriter):  # ours: the rest in one batch
        writer.add_messages(records[half:])
    else:
        for record in records[half:]:
            writer.add_message(*record)
    if metadata:
        writer.add_metadata("episode", metadata)
    writer.finish()


def _both(messages: Messages, topics: int, chunk_size: int, metadata: dict[str, str]) -> tuple[bytes, bytes]:
    ours, theirs = io.BytesIO(), io.BytesIO()
    _write(McapWriter(ours, chunk_size=chunk_size), messages, topics, metadata)
    reference = Writer(theirs, chunk_size=chunk_size, compression=CompressionType.ZSTD, enable_data_crcs=True)
    _write(reference, messages, topics, metadata)
    return ours.getvalue(), theirs.getvalue()


@settings(max_examples=60, deadline=None)
@given(
    messages=st.lists(
        st.tuples(
            st.integers(0, 5),
            st.integers(0, 2**40),
            st.binary(max_size=300),
            st.integers(0, 2**32 - 1),
        ),
        max_size=120,
    ),
    topics=st.integers(1, 4),
    chunk_size=st.sampled_from([1, 64, 700, 4096, 1 << 20]),
    metadata=st.dictionaries(st.text(max_size=8), st.text(max_size=20), max_size=3),
)
def test_same_bytes_as_the_mcap_writer(
    messages: Messages, topics: int, chunk_size: int, metadata: dict[str, str]
) -> None:
    """Any messages in any time order, over chunk sizes from one record per chunk to one chunk."""
    ours, theirs = _both(messages, topics, chunk_size, metadata)
    assert ours == theirs


def test_a_long_episode_spans_chunks_and_reads_back() -> None:
    messages = [(n % 3, n * 1000, b'{"row":%d}' % n, n) for n in range(20_000)]
    ours, theirs = _both(messages, 3, 1 << 16, {"k": "v"})
    assert ours == theirs
    reader = make_reader(io.BytesIO(ours), validate_crcs=True)
    summary = reader.get_summary()
    assert summary is not None and len(summary.chunk_indexes) > 3
    assert [m.data for _, _, m in reader.iter_messages(log_time_order=False)] == [m[2] for m in messages]
