"""Every piece of decoded text an artifact holds, with where it came from, for the personal-data scan.

For an MCAP episode: channel metadata (topics are fixed and checked by the reader), every message (its
JSON text and, decoded, every key and string value), the metadata records and the attachments (name,
media type, data as text). Schema records are not scanned: readers require them to equal
``schemas/json`` byte for byte.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

from stages.common.io.episode_io import McapContents

__all__ = ["channel_text", "grouped_texts", "json_strings", "mcap_texts"]


def json_strings(value: Any) -> Iterator[str]:
    """Every key and string value inside a decoded JSON value."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            yield item
        elif isinstance(item, dict):
            for key, child in item.items():
                yield str(key)
                stack.append(child)
        elif isinstance(item, list):
            stack.extend(item)


def _decoded(data: bytes) -> str:
    """The JSON text, plus its decoded strings when escapes (``\\``) could hide something."""
    text = data.decode("utf-8", errors="replace")
    if "\\" not in text:
        return text
    try:
        return text + "\n" + "\n".join(json_strings(json.loads(text)))
    except (ValueError, RecursionError):
        return text


def channel_text(datas: list[bytes]) -> str:
    """The messages' :func:`_decoded` texts joined by line breaks. When the joined bytes are ASCII without
    a ``\\`` (the writer's form) that is the joined bytes decoded once, which gives the same text."""
    joined = b"\n".join(datas)
    if joined.isascii() and b"\\" not in joined:
        return joined.decode("ascii")
    return "\n".join(_decoded(data) for data in datas)


def mcap_texts(contents: McapContents) -> Iterator[tuple[str, str]]:
    """``(where, text)`` pairs; messages of a channel are joined into one text (one scan per channel)."""
    by_channel: dict[int, list[bytes]] = {}
    for message in contents.messages:
        by_channel.setdefault(message.channel_id, []).append(message.data)
    return grouped_texts(contents, by_channel)


def grouped_texts(contents: McapContents, by_channel: dict[int, list[bytes]]) -> Iterator[tuple[str, str]]:
    """:func:`mcap_texts` with the messages' data given grouped by channel id, each channel's in file order
    (``contents.messages`` is not read); a channel with no message in ``by_channel`` gives no text."""
    for channel in contents.channels.values():
        # topics are not scanned: the reader accepts only the five fixed ones (FORMAT.md)
        text = "\n".join(f"{k}\n{v}" for k, v in channel.metadata.items())
        yield f"channel {channel.topic} metadata", text
    topics = {cid: ch.topic for cid, ch in contents.channels.items()}
    for cid, datas in sorted(by_channel.items()):
        if datas:
            yield f"messages on {topics.get(cid, cid)}", channel_text(datas)
    for record in contents.metadata:
        values = "\n".join(f"{k}\n{_decoded(v.encode())}" for k, v in record.metadata.items())
        yield f"metadata {record.name!r}", record.name + "\n" + values
    for number, attachment in enumerate(contents.attachments, 1):
        text = f"{attachment.name}\n{attachment.media_type}\n{_decoded(attachment.data)}"
        yield f"attachment {number}", text
