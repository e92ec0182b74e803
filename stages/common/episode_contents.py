"""Low-level, untrusting read of an episode MCAP: every record, CRC-checked, then decoded and validated.

:func:`read_mcap` returns the raw records (for ``miracle verify`` and the handoff, which also scan them);
:func:`decode_messages` checks them against this version's contract (FORMAT.md): schema records equal to
``schemas/json`` byte for byte, only the known channels, every message valid JSON matching its schema,
message timestamps equal to their log time, exactly one ``episode`` metadata record valid against
``miracle.episode``.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader

import schemas
from schemas.errors import ArtifactError, SchemaError

__all__ = ["DecodedEpisode", "McapContents", "decode_messages", "read_mcap"]

#: topic -> schema name, as written by ``episode_io.CHANNELS``.
_EXPECTED = {
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/participant/pose": "foxglove.PoseInFrame",
    "/participant/raw": "miracle.RawRow",
    "/stimulus/pose": "foxglove.PoseInFrame",
}
_RECORD_LIMIT = 256 * 2**20


@dataclass
class McapContents:
    """The records of one MCAP file, in file order (chunks already unpacked)."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: list[Metadata] = field(default_factory=list)
    attachments: list[Attachment] = field(default_factory=list)


@dataclass(frozen=True)
class DecodedEpisode:
    """Messages per topic as ``(log_time_ns, decoded JSON)`` and the decoded ``episode`` metadata."""

    by_topic: dict[str, list[tuple[int, Any]]]
    meta: dict[str, Any]


def read_mcap(path: Path) -> McapContents:
    """Every record of the MCAP at ``path``, with chunk and data-section CRCs checked."""
    contents = McapContents()
    try:
        with Path(path).open("rb") as handle:
            for record in StreamReader(handle, validate_crcs=True, record_size_limit=_RECORD_LIMIT).records:
                if isinstance(record, Schema):
                    contents.schemas[record.id] = record
                elif isinstance(record, Channel):
                    contents.channels[record.id] = record
                elif isinstance(record, Message):
                    contents.messages.append(record)
                elif isinstance(record, Metadata):
                    contents.metadata.append(record)
                elif isinstance(record, Attachment):
                    contents.attachments.append(record)
    except FileNotFoundError as err:
        msg = f"{path}: episode file is missing; re-run `miracle ingest`"
        raise ArtifactError(msg) from err
    except (McapError, CRCValidationError, struct.error, ValueError, EOFError, OSError, MemoryError) as err:
        msg = f"{path}: not a readable MCAP episode ({type(err).__name__}: {str(err)[:200]}); re-run ingest"
        raise ArtifactError(msg) from err
    return contents


def _check_schemas(contents: McapContents, path: Path) -> dict[int, str]:
    names: dict[int, str] = {}
    for sid, schema in contents.schemas.items():
        if schema.name not in _EXPECTED.values() or schema.encoding != "jsonschema":
            msg = f"{path}: unexpected schema {schema.name!r} ({schema.encoding}); not a MIRACLE episode"
            raise ArtifactError(msg)
        if schema.data != schemas.schema_bytes(schema.name):
            msg = f"{path}: schema {schema.name!r} differs from this version's schemas/json; re-run ingest"
            raise ArtifactError(msg)
        names[sid] = schema.name
    return names


def _check_channels(contents: McapContents, names: dict[int, str], path: Path) -> dict[int, str]:
    topics: dict[int, str] = {}
    for cid, channel in contents.channels.items():
        want = _EXPECTED.get(channel.topic)
        if want is None or names.get(channel.schema_id) != want or channel.message_encoding != "json":
            msg = f"{path}: unexpected channel {channel.topic!r}; not a MIRACLE episode of format 1"
            raise ArtifactError(msg)
        topics[cid] = channel.topic
    return topics


def _decode_meta(contents: McapContents, path: Path) -> dict[str, Any]:
    records = [m for m in contents.metadata if m.name == "episode"]
    if len(records) != 1 or len(contents.metadata) != 1:
        msg = f"{path}: expected exactly one metadata record 'episode', found {len(contents.metadata)}"
        raise ArtifactError(msg)
    try:
        meta = {k: json.loads(v) for k, v in records[0].metadata.items()}
    except ValueError as err:
        msg = f"{path}: metadata 'episode' holds a value that is not JSON ({err}); the file is damaged"
        raise ArtifactError(msg) from err
    schemas.validate("miracle.episode", meta, f"{path} metadata 'episode'")
    return meta


def _num(value: Any) -> bool:
    return type(value) is float or type(value) is int


def _stamp(value: Any) -> bool:
    return (
        type(value) is dict
        and value.keys() == {"sec", "nsec"}
        and type(value["sec"]) is int
        and type(value["nsec"]) is int
        and value["sec"] >= 0
        and 0 <= value["nsec"] <= 999_999_999
    )


def _is_pose(obj: Any) -> bool:
    """A fast check implying ``foxglove.PoseInFrame`` validity (stricter; jsonschema decides otherwise)."""
    try:
        position, orientation = obj["pose"]["position"], obj["pose"]["orientation"]
        return (
            _stamp(obj["timestamp"])
            and type(obj["frame_id"]) is str
            and all(_num(position[k]) for k in "xyz")
            and all(_num(orientation[k]) for k in "xyzw")
        )
    except (KeyError, TypeError):
        return False


_RAW_COLUMNS = frozenset(("time", "pos_x", "pos_z", "rot_y", "Sound On", "Lights On"))
_RAW_REPAIRS = frozenset(("whitespace_trimmed", "rot_y_wrapped"))


def _is_raw_row(obj: Any) -> bool:
    """A fast check that implies ``miracle.RawRow`` validity except the ``time`` pattern, checked here too."""
    try:
        fields, repaired = obj["fields"], obj["repaired"]
        time_text = fields["time"]
        return (
            obj.keys() == {"timestamp", "row_index", "fields", "repaired"}
            and _stamp(obj["timestamp"])
            and type(obj["row_index"]) is int
            and obj["row_index"] >= 0
            and fields.keys() <= _RAW_COLUMNS
            and {"pos_x", "pos_z", "rot_y"} <= fields.keys()
            and all(type(v) is str and len(v) <= 64 for v in fields.values())
            and type(time_text) is str
            and time_text.replace(".", "", 1).isdigit()
            and time_text.isascii()
            and not time_text.startswith(".")
            and not time_text.endswith(".")
            and type(repaired) is list
            and set(repaired) <= _RAW_REPAIRS
            and len(set(repaired)) == len(repaired)
        )
    except (KeyError, TypeError, AttributeError):
        return False


_FAST = {"/participant/pose": _is_pose, "/stimulus/pose": _is_pose, "/participant/raw": _is_raw_row}


def decode_messages(contents: McapContents, path: Path) -> DecodedEpisode:
    """Check ``contents`` against the format contract; return the decoded messages and metadata."""
    names = _check_schemas(contents, path)
    topics = _check_channels(contents, names, path)
    by_topic: dict[str, list[tuple[int, Any]]] = {t: [] for t in topics.values()}
    validators = {t: schemas.validator(_EXPECTED[t]) for t in by_topic}
    for message in contents.messages:
        topic = topics.get(message.channel_id)
        if topic is None:
            msg = f"{path}: a message on unknown channel id {message.channel_id}; the file is damaged"
            raise ArtifactError(msg)
        try:
            obj = json.loads(message.data)
        except ValueError as err:
            msg = f"{path}: a {topic} message is not JSON ({err}); the file is damaged, re-run ingest"
            raise ArtifactError(msg) from err
        fast = _FAST.get(topic)
        if not (fast is not None and fast(obj)) and not validators[topic].is_valid(obj):
            schemas.validate(_EXPECTED[topic], obj, f"{path} {topic} at {message.log_time} ns")
            raise SchemaError(f"{path} {topic}: message does not match its schema")  # pragma: no cover
        stamp = obj.get("timestamp") if type(obj) is dict else None
        if stamp is not None and stamp["sec"] * 1_000_000_000 + stamp["nsec"] != message.log_time:
            msg = f"{path}: a {topic} message's timestamp differs from its log_time; the file is damaged"
            raise ArtifactError(msg)
        by_topic[topic].append((message.log_time, obj))
    return DecodedEpisode(by_topic, _decode_meta(contents, path))
