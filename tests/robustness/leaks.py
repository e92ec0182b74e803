"""Everything an artifact folder (dataset, bundle) says, decoded, to search for planted markers.

:func:`artifact_texts` yields ``(where, text)`` for every path name below the folder, every file's bytes,
and, for every MCAP file (episodes and rosbag2 bags alike), every record with its chunks decompressed:
header, schema names and data, channel topics and metadata, message data, metadata names and values,
attachment names, media types and data. Messages are searched as bytes decoded with ``surrogateescape``
(CDR strings are plain bytes, JSON is text) and, when JSON, as every decoded key and string (so an
escaped ``\\u`` sequence cannot hide a marker).
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from stages.verify.texts import json_strings

__all__ = ["artifact_texts", "find_markers", "mcap_text"]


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


def artifact_texts(folder: Path) -> Iterator[tuple[str, str]]:
    """``(where, text)`` for every name, file and decoded MCAP below ``folder`` (module doc)."""
    folder = Path(folder)
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        yield f"name {rel!r}", rel
        if path.is_file() and not path.is_symlink():
            yield rel, _text(path.read_bytes())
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
