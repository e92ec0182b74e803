"""Everything an artifact folder (dataset, bundle) says, decoded, to search for planted markers.

:func:`artifact_texts` yields ``(where, text)`` for every path name below the folder, every file's bytes,
and, for every MCAP file (episodes and rosbag2 bags alike), every record with its chunks decompressed:
header, schema names and data, channel topics and metadata, message data, metadata names and values,
attachment names, media types and data. Messages are searched as bytes decoded with ``surrogateescape``
(CDR strings are plain bytes, JSON is text) and, when JSON, as every decoded key and string (so an
escaped ``\\u`` sequence cannot hide a marker).

An MCAP file's bytes are searched as :func:`readable_bytes` gives them: every byte as written, except that
a compressed chunk's payload is replaced by the records it decompresses to. Compressed bytes are not
text anybody reads (a reader sees only what they decompress to, which is searched), and as near-random
bytes they match a short marker by chance: zstd output of an episode's bag once held ``ONuR`` (any-case
``onur``, the real sample's operator) while its decompressed records held no ``onur`` at all.
"""

from __future__ import annotations

import io
import json
import re
import struct
from collections.abc import Iterator
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Chunk, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, get_chunk_data_stream

from stages.verify.texts import json_strings

__all__ = ["artifact_texts", "find_markers", "mcap_text", "readable_bytes"]


def _text(data: bytes) -> str:
    text = data.decode("utf-8", errors="surrogateescape")
    if "\\" not in text:  # no escape sequence: the decoded JSON strings are already in the text
        return text
    try:
        return text + "\n" + "\n".join(json_strings(json.loads(data)))
    except (ValueError, RecursionError):
        return text


def _record_text(record: object) -> str:
    if isinstance(record, Header):
        return f"{record.profile}\n{record.library}"
    if isinstance(record, Schema):
        return f"{record.name}\n{record.encoding}\n{_text(record.data)}"
    if isinstance(record, Channel):
        return f"{record.topic}\n{record.message_encoding}\n" + "\n".join(
            f"{k}\n{v}" for k, v in record.metadata.items()
        )
    if isinstance(record, Message):
        return _text(record.data)
    if isinstance(record, Metadata):
        return record.name + "\n" + "\n".join(f"{k}\n{_text(v.encode())}" for k, v in record.metadata.items())
    if isinstance(record, Attachment):
        return f"{record.name}\n{record.media_type}\n{_text(record.data)}"
    return ""


def mcap_text(path: Path) -> str:
    """Every record of the MCAP at ``path`` (chunks decompressed, CRCs checked), decoded, as one text."""
    with path.open("rb") as handle:
        return "\n".join(_record_text(r) for r in StreamReader(handle, validate_crcs=True).records)


_RECORD = struct.Struct("<BQ")  # an MCAP record's opcode and content length
_MAGIC = 8  # the MCAP magic's length
#: a chunk's start time, end time, uncompressed size, CRC, then its compression's name (MCAP spec, "Chunk")
_CHUNK_HEAD = struct.Struct("<QQQII")


def _chunk_parts(content: bytes) -> tuple[int, int, bytes] | None:
    """``(where the compressed payload starts, where it ends, its decompressed records)`` of a compressed
    chunk's ``content``, or ``None`` when it is not compressed or does not parse (its bytes are kept)."""
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(content)))
        if not chunk.compression:
            return None
        stream, size = get_chunk_data_stream(chunk, validate_crc=True)
        records = stream.read(size)
    except Exception:  # anything that does not decompress is searched as it is
        return None
    start = _CHUNK_HEAD.size + len(chunk.compression.encode()) + 8
    if content[start : start + len(chunk.data)] != chunk.data:
        return None
    return start, start + len(chunk.data), records


def readable_bytes(data: bytes) -> bytes:
    """The bytes of an MCAP file with every compressed chunk payload decompressed in place (module doc):
    nothing else changes, and whatever does not parse as a record (or decompress) is kept as it is."""
    out, pos = [data[:_MAGIC]], _MAGIC
    while pos + _RECORD.size <= len(data):
        opcode, length = _RECORD.unpack_from(data, pos)
        end = pos + _RECORD.size + length
        if end > len(data):
            break
        parts = _chunk_parts(data[pos + _RECORD.size : end]) if opcode == Opcode.CHUNK else None
        if parts is None:
            out.append(data[pos:end])
        else:
            start, stop, records = parts
            base = pos + _RECORD.size
            out += [data[pos : base + start], records, data[base + stop : end]]
        pos = end
    out.append(data[pos:])
    return b"".join(out)


def artifact_texts(folder: Path) -> Iterator[tuple[str, str]]:
    """``(where, text)`` for every name, file and decoded MCAP below ``folder`` (module doc)."""
    folder = Path(folder)
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        yield f"name {rel!r}", rel
        if path.is_file() and not path.is_symlink():
            data = path.read_bytes()
            yield rel, _text(readable_bytes(data) if path.suffix == ".mcap" else data)
            if path.suffix == ".mcap":
                yield f"{rel} (decoded records)", mcap_text(path)


_PLANTED = re.compile(r"zq[a-z]+[0-9a-f]{8}")


def find_markers(folders: list[Path], markers: list[str]) -> tuple[list[str], int]:
    """``(findings, texts searched)``: one finding ``"<where>: <marker>"`` per marker found (any case).

    Planted markers (``zq<tag><8 hex>``, see ``markers``) are found in one regex pass per text; any other
    marker by substring, except that an all-digit one (a date or time from a DeFINE id) counts only as a
    number of its own, not as digits inside a longer number (``4.4971332191`` holds no time of day)."""
    planted = {m.lower() for m in markers if _PLANTED.fullmatch(m.lower())}
    others = [
        (m.lower(), re.compile(rf"(?<![0-9.]){m}(?![0-9])") if m.isdigit() else None)
        for m in markers
        if m.lower() not in planted
    ]
    findings: list[str] = []
    searched = 0
    for folder in folders:
        for where, text in artifact_texts(folder):
            searched += 1
            low = text.lower()
            hits = {m.group() for m in _PLANTED.finditer(low)} & planted
            hits |= {m for m, rx in others if (m in low if rx is None else rx.search(low))}
            findings.extend(f"{where}: {m}" for m in sorted(hits))
    return findings, searched
