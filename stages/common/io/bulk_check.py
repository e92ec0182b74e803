"""Every message of an episode checked against its channel's JSON Schema in bulk, one channel at a time.

The writer gives pose (``foxglove.PoseInFrame``) and raw-row (``miracle.RawRow``) messages one exact byte
form. A channel whose messages, joined by line breaks, all match that form (one regular expression,
:func:`re.Pattern.findall`, over the whole channel) is valid without decoding a message: each template
accepts only JSON that the schema accepts (ASCII strings without escapes, within ``maxLength``; ``nsec``
of at most nine digits; the ``time`` column's pattern; the ``repaired`` enum, each reason at most once),
and each message's ``timestamp`` is compared with its log time from the captured digits. Any other
channel (``/tf``, ``/scene``, ``/episode``, or a template channel with one message in another form) is
checked message by message: ``json.loads`` and the compiled validator (:func:`schemas.validate`).

:func:`messages_valid` only answers yes or no. On no, the caller runs its message-by-message check, which
finds and words the first problem; so this shortcut never changes which files are refused or how.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Collection, Iterable

import numpy as np
from mcap.records import Message
from miracle_reader.episode import PoseArrays, channel_schema, exact_poses

import schemas
from schemas.errors import SchemaError

__all__ = ["channels_valid", "checked_poses", "messages_valid"]

_NS = 1_000_000_000
#: The largest ``sec`` whose ``sec * 1e9 + nsec`` stays inside int64 (larger ones go the exact way).
_MAX_SEC = (2**63 - 1) // _NS - 1
_SEC = rb"(0|[1-9][0-9]*)"
_NSEC = rb"(0|[1-9][0-9]{0,8})"  # at most 999999999 (the schemas' maximum)
_INDEX = rb"(?:0|[1-9][0-9]*)"
_NUMBER = rb"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?"
#: A JSON string of printable ASCII without escapes (any such string is valid UTF-8 and decodes to itself).
_CHARS = rb"[\x20\x21\x23-\x5b\x5d-\x7e]"
_STAMP = rb'\{"timestamp":\{"sec":' + _SEC + rb',"nsec":' + _NSEC + rb"\},"


def _vector(keys: str) -> bytes:
    return rb"\{" + b",".join(b'"' + k.encode() + b'":' + _NUMBER for k in keys) + rb"\}"


_POSE = re.compile(
    rb"^"
    + _STAMP
    + rb'"frame_id":"'
    + _CHARS
    + rb'*","pose":\{"position":'
    + _vector("xyz")
    + rb',"orientation":'
    + _vector("xyzw")
    + rb"\}\}$",
    re.MULTILINE,
)
#: ``miracle.RawRow``: column -> text template (``time`` by its pattern, the others up to 64 characters).
_TEXT_64 = b'"' + _CHARS + rb'{0,64}"'
_RAW_TEXT = {"time": rb'"[0-9]+(?:\.[0-9]+)?"'} | dict.fromkeys(
    ("pos_x", "pos_z", "rot_y", "Sound On", "Lights On"), _TEXT_64
)
_RAW_REQUIRED = frozenset(("time", "pos_x", "pos_z", "rot_y"))
_REPAIRED = rb'\[(?:"whitespace_trimmed"(?:,"rot_y_wrapped")?|"rot_y_wrapped"(?:,"whitespace_trimmed")?)?\]'


def _raw_template(first: bytes) -> re.Pattern[bytes] | None:
    """The raw-row template with the columns of ``first``, in its order (None: not a plain raw row)."""
    try:
        columns = list(json.loads(first)["fields"])
    except (ValueError, KeyError, TypeError, RecursionError):
        return None
    if not _RAW_REQUIRED <= set(columns) <= _RAW_TEXT.keys():
        return None
    fields = b",".join(b'"' + c.encode() + b'":' + _RAW_TEXT[c] for c in columns)
    body = rb'"row_index":' + _INDEX + rb',"fields":\{' + fields + rb'\},"repaired":' + _REPAIRED
    return re.compile(rb"^" + _STAMP + body + rb"\}$", re.MULTILINE)


#: One channel's messages as ``(log_time, data)``, in file order.
Timed = list[tuple[int, bytes]]


def _stamps_match(messages: Timed, stamps: list[tuple[bytes, bytes]]) -> bool:
    """Whether the template matched every message once and each timestamp equals its log time."""
    return len(stamps) == len(messages) and all(
        int(sec) * _NS + int(nsec) == log_time
        for (log_time, _), (sec, nsec) in zip(messages, stamps, strict=True)
    )


def _by_template(messages: Timed, template: re.Pattern[bytes] | None) -> bool:
    if template is None:
        return False
    joined = b"\n".join(data for _, data in messages)
    if joined.count(b"\n") != len(messages) - 1:  # a message holding a line break of its own
        return False
    return _stamps_match(messages, template.findall(joined))


def _pose_channel(messages: Timed) -> bool:
    return _by_template(messages, _POSE)


def _raw_channel(messages: Timed) -> bool:
    return _by_template(messages, _raw_template(messages[0][1]))


def _each(messages: Timed, name: str) -> bool:
    """Each message decoded and validated on its own (the channels without a template)."""
    for log_time, data in messages:
        try:
            obj = json.loads(data)
            schemas.validate(name, obj, "message")
            stamp = obj.get("timestamp") if type(obj) is dict else None
            if stamp is not None and stamp["sec"] * _NS + stamp["nsec"] != log_time:
                return False
        except (ValueError, RecursionError, SchemaError, KeyError, TypeError):
            return False
    return True


_TEMPLATES: dict[str, Callable[[Timed], bool]] = {
    "foxglove.PoseInFrame": _pose_channel,
    "miracle.RawRow": _raw_channel,
}


def checked_poses(messages: list[tuple[int, bytes]]) -> PoseArrays | None:
    """A pose channel's arrays (the reader's :func:`miracle_reader.episode.exact_poses`, one pass for both
    the check and the decoding) when they prove it valid: every message in the reader's exact form (the
    :data:`_POSE` template with frame ``room`` and a quaternion's x and y ``0.0``, so valid whenever
    ``nsec`` has at most nine digits) and every timestamp equal to its log time; else None."""
    arrays = exact_poses(messages)
    if arrays is None:
        return None
    stamps = arrays[0]
    if np.any(stamps[:, 1] > _NS - 1) or np.any(stamps[:, 0] > _MAX_SEC):
        return None
    try:
        log_times = np.fromiter((ns for ns, _ in messages), dtype=np.int64, count=len(messages))
    except OverflowError:
        return None
    return arrays if np.array_equal(stamps[:, 0] * _NS + stamps[:, 1], log_times) else None


def messages_valid(
    messages: Iterable[Message], topics: dict[int, str], checked: Collection[int] = ()
) -> bool:
    """Whether every message is on a channel of ``topics`` (channel id -> topic, already checked), valid
    against its channel's schema, with its ``timestamp`` (when it has one) equal to its log time. The
    channels in ``checked`` were proven so by :func:`checked_poses` and are not checked again."""
    by_channel: dict[int, Timed] = {}
    for message in messages:
        by_channel.setdefault(message.channel_id, []).append((message.log_time, message.data))
    return channels_valid(by_channel, topics, checked)


def channels_valid(
    by_channel: dict[int, Timed], topics: dict[int, str], checked: Collection[int] = ()
) -> bool:
    """:func:`messages_valid` of messages already grouped by channel id (each channel's in file order)."""
    for cid, group in by_channel.items():
        if not group:
            continue  # a channel without messages: nothing to check (messages_valid never sees one)
        if cid in checked:
            continue
        name = channel_schema(topics[cid]) if cid in topics else None
        if name is None:
            return False
        check = _TEMPLATES.get(name)
        if not ((check is not None and check(group)) or _each(group, name)):
            return False
    return True
