"""A fast MCAP writer: exactly the bytes of ``mcap.writer.Writer`` with the episode format's options.

The episode writer used ``mcap``'s ``Writer`` (chunked, zstd, every index, schemas and channels repeated in
the summary, statistics, summary offsets, CRCs of the summary, the chunks and the data section). That class
builds every message record through a dozen small writes and a seek; at ~270,000 messages per study that was
two thirds of ingest's time. :class:`McapWriter` keeps the same API (``start``, ``register_schema``,
``register_channel``, ``add_message``, ``add_metadata``, ``finish``) and the same rules (a chunk is closed
after the record that takes it past ``chunk_size``; message indexes per channel in first-seen order), but
packs a message record with one ``struct`` call and a message index in one go. Every other record (there
are a few per file) is written by ``mcap``'s own record classes, so the layout cannot drift.
tests/stages/common/io/test_mcap_writer.py checks byte equality with ``mcap.writer.Writer``.
"""

from __future__ import annotations

import struct
import sys
import zlib
from array import array
from collections.abc import Iterable
from typing import IO

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC

__all__ = ["McapWriter"]

#: opcode, record length, channel id, sequence, log time, publish time (the message data follows)
_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_HEAD = _MESSAGE.size - 9  # the record's own fields before the data
_OPCODE = int(Opcode.MESSAGE)
#: opcode, record length, channel id, byte length of the (log time, offset) pairs
_INDEX = struct.Struct("<BQHI")


def _record(record: McapRecord) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return bytes(builder.end())  # type: ignore[no-untyped-call]  # mcap leaves end() unannotated


def _u64(values: list[int]) -> bytes:
    packed = array("Q", values)
    if sys.byteorder != "little":
        packed.byteswap()
    return packed.tobytes()


class McapWriter:
    """Writes an MCAP file to ``output`` (see the module docstring); zstd chunks of ``chunk_size`` bytes."""

    def __init__(self, output: IO[bytes], chunk_size: int = 1 << 20) -> None:
        self._out = output
        self._pos = 0
        self._crc = 0
        self._chunk_size = chunk_size
        self._chunk: list[bytes] = []
        self._chunk_len = 0
        self._chunk_messages = 0
        self._chunk_start = 0
        self._chunk_end = 0
        self._index: dict[int, list[int]] = {}
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._messages = 0
        self._start = 0
        self._end = 0
        self._chunks = 0

    def _write(self, data: bytes) -> None:
        """Write data-section bytes (counted in the data section's CRC)."""
        self._crc = zlib.crc32(data, self._crc)
        self._out.write(data)
        self._pos += len(data)

    def _add_to_chunk(self, data: bytes) -> None:
        self._chunk.append(data)
        self._chunk_len += len(data)
        if self._chunk_len > self._chunk_size:
            self._finish_chunk()

    def start(self, profile: str = "", library: str = "") -> None:
        """The magic and the header record."""
        self._write(MCAP0_MAGIC)
        self._write(_record(Header(profile, library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Add a schema record to the current chunk; return its id (1, 2, ...)."""
        schema = Schema(id=len(self._schemas) + 1, data=data, encoding=encoding, name=name)
        self._schemas.append(schema)
        self._add_to_chunk(_record(schema))
        return schema.id

    def register_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str] | None = None
    ) -> int:
        """Add a channel record to the current chunk; return its id (1, 2, ...)."""
        channel = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata=dict(metadata or {}),
        )
        self._channels.append(channel)
        self._add_to_chunk(_record(channel))
        return channel.id

    def add_message(
        self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0
    ) -> None:
        """Add a message record to the current chunk (closed once it is larger than ``chunk_size``)."""
        self.add_messages(((channel_id, log_time, data, publish_time, sequence),))

    def add_messages(self, messages: Iterable[tuple[int, int, bytes, int, int]]) -> None:
        """:meth:`add_message` of each ``(channel_id, log_time, data, publish_time, sequence)`` in order; the
        per-message bookkeeping runs on local variables, written back when a chunk closes and at the end."""
        pack, limit, counts = _MESSAGE.pack, self._chunk_size, self._counts
        total, start, end = self._messages, self._start, self._end
        chunk, size, in_chunk = self._chunk, self._chunk_len, self._chunk_messages
        chunk_start, chunk_end, index = self._chunk_start, self._chunk_end, self._index
        # plain comparisons: cheaper than min()/max() calls, once per message
        for channel_id, log_time, data, publish_time, sequence in messages:
            if total == 0 or log_time < start:
                start = log_time
            if log_time > end:  # noqa: PLR1730
                end = log_time
            if in_chunk == 0 or log_time < chunk_start:
                chunk_start = log_time
            if log_time > chunk_end:  # noqa: PLR1730
                chunk_end = log_time
            total += 1
            in_chunk += 1
            counts[channel_id] = counts.get(channel_id, 0) + 1
            pairs = index.get(channel_id)
            if pairs is None:
                pairs = index[channel_id] = []
            pairs.append(log_time)
            pairs.append(size)
            length = len(data)
            chunk.append(pack(_OPCODE, _MESSAGE_HEAD + length, channel_id, sequence, log_time, publish_time))
            chunk.append(data)
            size += _MESSAGE.size + length
            if size > limit:
                self._messages, self._start, self._end = total, start, end
                self._chunk_len, self._chunk_messages = size, in_chunk
                self._chunk_start, self._chunk_end = chunk_start, chunk_end
                self._finish_chunk()
                chunk, size, in_chunk, chunk_start, chunk_end, index = self._chunk, 0, 0, 0, 0, self._index
        self._messages, self._start, self._end = total, start, end
        self._chunk_len, self._chunk_messages = size, in_chunk
        self._chunk_start, self._chunk_end = chunk_start, chunk_end

    def _finish_chunk(self) -> None:
        if self._chunk_messages == 0:
            return
        self._chunks += 1
        data = b"".join(self._chunk)
        compressed = zstandard.compress(data)
        chunk = _record(
            Chunk(
                compression="zstd",
                data=compressed,
                message_start_time=self._chunk_start,
                message_end_time=self._chunk_end,
                uncompressed_crc=zlib.crc32(data),
                uncompressed_size=len(data),
            )
        )
        chunk_start = self._pos
        self._write(chunk)
        offsets: dict[int, int] = {}
        indexes: list[bytes] = []
        length = 0
        for channel_id, pairs in self._index.items():
            offsets[channel_id] = self._pos + length
            body = _u64(pairs)
            record = _INDEX.pack(Opcode.MESSAGE_INDEX, 6 + len(body), channel_id, len(body)) + body
            indexes.append(record)
            length += len(record)
        self._write(b"".join(indexes))
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=self._chunk_start,
                message_end_time=self._chunk_end,
                chunk_start_offset=chunk_start,
                chunk_length=len(chunk),
                message_index_offsets=offsets,
                message_index_length=length,
                compression="zstd",
                compressed_size=len(compressed),
                uncompressed_size=len(data),
            )
        )
        self._chunk, self._chunk_len, self._chunk_messages = [], 0, 0
        self._chunk_start = self._chunk_end = 0
        self._index = {}

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record (after the chunk in progress)."""
        record = _record(Metadata(name=name, metadata=data))
        self._metadata_indexes.append(MetadataIndex(offset=self._pos, length=len(record), name=name))
        self._write(record)

    def _summary(self, start: int) -> tuple[bytes, int]:
        """The summary section and where its summary offsets start."""
        statistics = Statistics(
            attachment_count=0,
            channel_count=len(self._channels),
            channel_message_counts=self._counts,
            chunk_count=self._chunks,
            message_count=self._messages,
            metadata_count=len(self._metadata_indexes),
            message_start_time=self._start,
            message_end_time=self._end,
            schema_count=len(self._schemas),
        )
        groups: list[tuple[int, list[McapRecord]]] = [
            (Opcode.SCHEMA, list(self._schemas)),
            (Opcode.CHANNEL, list(self._channels)),
            (Opcode.STATISTICS, [statistics]),
            (Opcode.CHUNK_INDEX, list(self._chunk_indexes)),
            (Opcode.ATTACHMENT_INDEX, []),
            (Opcode.METADATA_INDEX, list(self._metadata_indexes)),
        ]
        parts: list[bytes] = []
        offsets: list[bytes] = []
        length = 0
        for opcode, records in groups:
            group = b"".join(_record(r) for r in records)
            offsets.append(
                _record(
                    SummaryOffset(group_opcode=opcode, group_start=start + length, group_length=len(group))
                )
            )
            parts.append(group)
            length += len(group)
        return b"".join(parts) + b"".join(offsets), start + length

    def finish(self) -> None:
        """Close the last chunk; write the data end, the summary, the footer and the closing magic."""
        self._finish_chunk()
        self._write(_record(DataEnd(self._crc)))
        start = self._pos
        summary, offsets_start = self._summary(start)
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, start, offsets_start), crc)
        footer = _record(Footer(summary_start=start, summary_offset_start=offsets_start, summary_crc=crc))
        self._out.write(summary + footer + MCAP0_MAGIC)
