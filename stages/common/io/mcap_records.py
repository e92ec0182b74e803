"""The records of an MCAP file as ``mcap``'s own record objects, with Message and Message Index records
read in bulk.

``mcap``'s :class:`~mcap.stream_reader.StreamReader` reads a chunk's records field by field through a
stream (eight Python calls per message, two per message-index entry), which made reading an episode cost as
much as everything else ``miracle verify`` does. :func:`mcap_records` keeps that reader for the top-level
records (magic, lengths, record size limit, data-section CRC, summary), checks each Message Index's
framing with one ``struct`` call instead of building its entries, and reads chunks with :func:`chunk_records`.
:func:`chunk_records` decompresses and CRC-checks the chunk exactly as ``mcap``
does (:func:`mcap.stream_reader.get_chunk_data_stream`), reads Schema and Channel records with ``mcap``'s
own parsers, skips unknown opcodes as the MCAP spec asks, and reads each Message with one ``struct`` call.
Both are stricter than ``mcap`` where that reader is lenient: a record whose length runs past the end of
the chunk, a Message shorter than its 22-byte header, or a Message Index whose entries do not fit its
record raises :class:`ValueError` instead of being read short.
"""

from __future__ import annotations

import io
import struct
from collections.abc import Callable, Iterator

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, McapRecord, Message, Schema
from mcap.stream_reader import StreamReader, get_chunk_data_stream

__all__ = ["Grouped", "chunk_records", "grouped_records", "mcap_records"]

_RECORD = struct.Struct("<BQ")
_OP_MESSAGE = int(Opcode.MESSAGE)
#: opcode, record length, then the Message's channel id, sequence, log time, publish time (MCAP spec)
_MESSAGE = struct.Struct("<BQHIQQ")
#: channel id, length of the (timestamp, offset) entries (MCAP spec, "Message Index")
_INDEX_HEAD = struct.Struct("<HI")
_PARSERS = {Opcode.SCHEMA: Schema.read, Opcode.CHANNEL: Channel.read}
#: Messages by channel id as ``(log_time, data)``, each channel's in file order (:func:`grouped_records`).
Grouped = dict[int, list[tuple[int, bytes]]]


def _chunk_bytes(chunk: Chunk) -> bytes:
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    return stream.read(size)


def _other_record(data: bytes, pos: int, buffer: io.BytesIO, append: Callable[[McapRecord], None]) -> int:
    """Read the record at ``pos`` of a chunk's ``data`` that is not a whole Message (``buffer`` holds the
    same bytes): a Schema or Channel is appended, an unknown opcode skipped (MCAP spec), framing errors
    raised; the position of the next record."""
    end = len(data)
    if pos + 9 > end:
        raise ValueError(f"chunk record header cut off at byte {pos}")
    opcode, length = _RECORD.unpack_from(data, pos)
    body = pos + 9
    if body + length > end:
        raise ValueError(f"chunk record of {length} bytes at byte {pos} runs past the chunk's end")
    if opcode == _OP_MESSAGE:
        raise ValueError(f"message record at byte {pos} is cut off")
    if opcode not in _PARSERS:
        return body + int(length)  # an unknown record: skipped (MCAP spec)
    buffer.seek(body)
    stream = ReadDataStream(buffer)
    append(_PARSERS[opcode](stream))
    return body + int(stream.count)  # as mcap's reader: the next record follows what the parser read


def chunk_records(chunk: Chunk) -> list[McapRecord]:
    """The Schema, Channel and Message records of ``chunk``, in order (its CRC checked when it has one)."""
    data = _chunk_bytes(chunk)
    end = len(data)
    buffer = io.BytesIO(data)
    records: list[McapRecord] = []
    append = records.append
    head = _MESSAGE.unpack_from
    pos = 0
    while pos < end:
        if data[pos] == _OP_MESSAGE and pos + _MESSAGE.size <= end:  # nearly every record
            _op, length, channel, sequence, log_time, publish_time = head(data, pos)
            stop = pos + 9 + length
            if stop > end or length < _MESSAGE.size - 9:
                raise ValueError(f"message record of {length} bytes at byte {pos} is cut off or too short")
            append(Message(channel, log_time, data[pos + _MESSAGE.size : stop], publish_time, sequence))
            pos = stop
            continue
        pos = _other_record(data, pos, buffer, append)
    return records


def _chunk_grouped(chunk: Chunk, grouped: Grouped) -> list[McapRecord]:
    """:func:`chunk_records` with each Message appended to ``grouped`` as ``(log_time, data)`` instead of
    built as a record: the same bytes read, the same checks, the same errors (keep the two in step)."""
    data = _chunk_bytes(chunk)
    end = len(data)
    buffer = io.BytesIO(data)
    records: list[McapRecord] = []
    head = _MESSAGE.unpack_from
    op_message, size = _OP_MESSAGE, _MESSAGE.size  # locals: this loop runs once per message
    shortest, last = size - 9, end - size
    pos = 0
    while pos < end:
        if data[pos] == op_message and pos <= last:  # nearly every record
            _op, length, channel, _sequence, log_time, _publish_time = head(data, pos)
            stop = pos + 9 + length
            if stop > end or length < shortest:
                raise ValueError(f"message record of {length} bytes at byte {pos} is cut off or too short")
            try:
                grouped[channel].append((log_time, data[pos + size : stop]))
            except KeyError:
                grouped[channel] = [(log_time, data[pos + size : stop])]
            pos = stop
            continue
        pos = _other_record(data, pos, buffer, records.append)
    return records


class _Reader(StreamReader):
    """``mcap``'s reader, with each top-level MessageIndex checked by one ``struct`` call and not parsed
    into a list of entries (nothing here uses it); every other record is ``mcap``'s."""

    def _read_record(self, opcode: int, length: int) -> McapRecord | None:
        if opcode != Opcode.MESSAGE_INDEX:
            return super()._read_record(opcode, length)
        body = self._stream.read(length)  # through the stream: the data-section CRC covers it
        if len(body) != length or length < _INDEX_HEAD.size:
            raise ValueError(f"message index record of {length} bytes is cut off or too short")
        _channel, size = _INDEX_HEAD.unpack_from(body)
        if size % 16 or _INDEX_HEAD.size + size > length:
            raise ValueError(f"message index of {size} bytes does not fit its record of {length} bytes")
        return None


def _top_records(data: bytes, record_size_limit: int) -> Iterator[McapRecord]:
    """The top-level records of ``data`` (chunks unopened), every CRC checked."""
    reader = _Reader(
        io.BytesIO(data), emit_chunks=True, validate_crcs=True, record_size_limit=record_size_limit
    )
    return reader.records


def mcap_records(data: bytes, record_size_limit: int) -> Iterator[McapRecord]:
    """Every record of the MCAP file ``data`` in file order, each chunk's in its place, with the chunk and
    data-section CRCs checked (``mcap``'s ``StreamReader(validate_crcs=True)``, faster; module docstring)."""
    for record in _top_records(data, record_size_limit):
        if isinstance(record, Chunk):
            yield from chunk_records(record)
        else:
            yield record


def grouped_records(data: bytes, record_size_limit: int, grouped: Grouped) -> Iterator[McapRecord]:
    """:func:`mcap_records` with every Message, in a chunk or not, appended to ``grouped`` (channel id ->
    ``(log_time, data)`` in file order) instead of yielded: the same reads and checks, no record object
    per message (``miracle verify`` groups messages by channel anyway)."""
    for record in _top_records(data, record_size_limit):
        if isinstance(record, Chunk):
            yield from _chunk_grouped(record, grouped)
        elif isinstance(record, Message):
            grouped.setdefault(record.channel_id, []).append((record.log_time, record.data))
        else:
            yield record
