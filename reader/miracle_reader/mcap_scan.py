"""A small, strict walk over the records of an MCAP file held in memory (MCAP spec, "Records").

It returns what the episode decoder needs, grouped by channel: the channels (topic, schema name, message
encoding, metadata), every message's ``(log_time, data)`` and every metadata record. Chunks are
decompressed (zstd, lz4 or none) and their CRC checked; the data section's and the summary's CRCs are
checked when the file has them; unknown opcodes are skipped, as the spec asks. Anything malformed raises
:class:`ReaderError` naming the file. Reading the bytes this way, instead of building one record object
per message, is what keeps loading at least as fast as a bare ``mcap`` loop.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from miracle_reader.errors import ReaderError

__all__ = ["McapChannel", "McapScan", "scan_mcap"]

MAGIC = b"\x89MCAP0\r\n"
_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 0x03, 0x04, 0x05, 0x06
_OP_FOOTER, _OP_METADATA, _OP_DATA_END = 0x02, 0x0C, 0x0F
#: Footer: opcode, length (20), summary start, summary offset start, summary CRC.
_FOOTER = struct.Struct("<B8xQQI")
_FOOTER_SIZE = _FOOTER.size
_RECORD = struct.Struct("<BQ")
#: record opcode and length, then a Message's channel id, sequence and log time (publish time follows)
_MESSAGE_HEAD = struct.Struct("<BQHIQ")
_CHUNK = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")


@dataclass(frozen=True)
class McapChannel:
    """A Channel record with its schema's name resolved."""

    topic: str
    schema_name: str
    message_encoding: str
    metadata: dict[str, str]


@dataclass
class McapScan:
    """Channels by id, messages by channel id as ``(log_time, data)``, metadata records as ``(name, map)``."""

    channels: dict[int, McapChannel] = field(default_factory=dict)
    messages: dict[int, list[tuple[int, bytes]]] = field(default_factory=dict)
    metadata: list[tuple[str, dict[str, str]]] = field(default_factory=list)


def _records(buf: bytes, start: int, end: int) -> Iterator[tuple[int, int, int]]:
    """``(opcode, body start, body length)`` of each record in ``buf[start:end]``."""
    pos = start
    while pos < end:
        if pos + 9 > end:
            raise ValueError(f"record header cut off at byte {pos}")
        opcode, length = _RECORD.unpack_from(buf, pos)
        pos += 9
        if pos + length > end:
            raise ValueError(f"record of {length} bytes at byte {pos} runs past the end")
        yield opcode, pos, length
        pos += length


def _string(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, pos)
    return buf[pos + 4 : pos + 4 + n].decode("utf-8"), pos + 4 + n


def _string_map(buf: bytes, pos: int) -> tuple[dict[str, str], int]:
    (size,) = _U32.unpack_from(buf, pos)
    pos += 4
    end = pos + size
    out: dict[str, str] = {}
    while pos < end:
        key, pos = _string(buf, pos)
        out[key], pos = _string(buf, pos)
    return out, end


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        import zstandard  # noqa: PLC0415 (a dependency of mcap)

        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame  # noqa: PLC0415 (a dependency of mcap)

        return bytes(lz4.frame.decompress(data))
    raise ValueError(f"unknown chunk compression {compression!r}")


class _Scanner:
    def __init__(self) -> None:
        self.out = McapScan()
        self.schemas: dict[int, str] = {}
        self.pending: list[tuple[int, int, str, str, dict[str, str]]] = []

    def inner(self, buf: bytes, start: int, end: int) -> None:
        """Schema, Channel and Message records (inside a chunk or in the data section).

        Messages, nearly every record, are read with one ``struct`` call for the record header and the
        message header together (a generator per record would cost more than the parsing)."""
        messages = self.out.messages
        head = _MESSAGE_HEAD.unpack_from
        pos = start
        while pos < end:
            if pos + 9 > end:
                raise ValueError(f"record header cut off at byte {pos}")
            if buf[pos] == _OP_MESSAGE and pos + 31 <= end:
                _op, length, channel, _seq, log_time = head(buf, pos)
                stop = pos + 9 + length
                if stop > end or length < 22:
                    raise ValueError(f"message record at byte {pos} runs past the end")
                try:
                    messages[channel].append((log_time, buf[pos + 31 : stop]))
                except KeyError:
                    messages[channel] = [(log_time, buf[pos + 31 : stop])]
                pos = stop
                continue
            opcode, length = _RECORD.unpack_from(buf, pos)
            body, pos = pos + 9, pos + 9 + length
            if pos > end:
                raise ValueError(f"record of {length} bytes at byte {body} runs past the end")
            if opcode == _OP_SCHEMA:
                (sid,) = _U16.unpack_from(buf, body)
                self.schemas[sid] = _string(buf, body + 2)[0]
            elif opcode == _OP_CHANNEL:
                cid, sid = _U16.unpack_from(buf, body)[0], _U16.unpack_from(buf, body + 2)[0]
                topic, p = _string(buf, body + 4)
                encoding, p = _string(buf, p)
                meta, _ = _string_map(buf, p)
                self.pending.append((cid, sid, topic, encoding, meta))

    def chunk(self, buf: bytes, pos: int) -> None:
        _start, _end, size, crc = _CHUNK.unpack_from(buf, pos)
        compression, p = _string(buf, pos + _CHUNK.size)
        (n,) = _U64.unpack_from(buf, p)
        raw = _decompress(compression, buf[p + 8 : p + 8 + n], size)
        if len(raw) != size or (crc and zlib.crc32(raw) != crc):
            raise ValueError("chunk CRC or size mismatch")
        self.inner(raw, 0, len(raw))

    def finish(self) -> McapScan:
        for cid, sid, topic, encoding, meta in self.pending:
            self.out.channels[cid] = McapChannel(topic, self.schemas.get(sid, ""), encoding, meta)
        return self.out


def _check_summary_crc(data: bytes) -> None:
    """The footer's CRC over the summary section, when the file has a summary and a CRC (MCAP spec,
    "Footer": it covers the summary up to and including the footer's ``summary_offset_start``)."""
    footer = len(data) - len(MAGIC) - _FOOTER_SIZE
    opcode, summary_start, _offsets, crc = _FOOTER.unpack_from(data, footer)
    if opcode != _OP_FOOTER:
        raise ValueError("no footer record before the closing magic")
    if summary_start and crc and zlib.crc32(data[summary_start : footer + 25]) != crc:
        raise ValueError("summary CRC mismatch")


def scan_mcap(data: bytes, path: Path) -> McapScan:
    """The channels, messages and metadata of the MCAP file ``data`` (read from ``path``)."""
    if len(data) < 2 * len(MAGIC) + _FOOTER_SIZE or not (data.startswith(MAGIC) and data.endswith(MAGIC)):
        raise ReaderError(f"{path}: not an MCAP file (no MCAP magic at both ends); copy it again")
    scanner = _Scanner()
    try:
        _check_summary_crc(data)
        for opcode, pos, _length in _records(data, len(MAGIC), len(data) - len(MAGIC)):
            if opcode == _OP_CHUNK:
                scanner.chunk(data, pos)
            elif opcode == _OP_METADATA:
                name, p = _string(data, pos)
                scanner.out.metadata.append((name, _string_map(data, p)[0]))
            elif opcode == _OP_DATA_END:
                (crc,) = _U32.unpack_from(data, pos)
                if crc and zlib.crc32(data[: pos - 9]) != crc:
                    raise ValueError("data section CRC mismatch")
                break
            elif opcode in (_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE):
                scanner.inner(data, pos - 9, pos + _length)
    except (ValueError, struct.error, UnicodeDecodeError, MemoryError) as err:
        raise ReaderError(f"{path}: damaged MCAP file ({err}); copy it again") from err
    except Exception as err:  # zstd and lz4 raise their own types on damaged chunks
        raise ReaderError(f"{path}: damaged MCAP file ({type(err).__name__}: {err}); copy it again") from err
    return scanner.finish()
