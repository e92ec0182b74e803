"""Low-level, untrusting read of an episode MCAP: every record, CRC-checked, then decoded and validated.

:func:`read_mcap` returns the raw records (for ``miracle verify`` and the handoff, which also scan them);
:func:`decode_messages` checks them against this version's contract (FORMAT.md): schema records equal to
``schemas/json`` byte for byte, only the known channels, every message valid JSON matching its schema,
message timestamps equal to their log time, exactly one ``episode`` metadata record valid against
``miracle.episode``, and one ``/episode`` message equal to :func:`episode_message` of that record.
"""

from __future__ import annotations

import json
import struct
import zlib
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.records import Attachment, Channel, Message, Metadata, Schema
from miracle_reader.episode import CHANNELS as READER_CHANNELS
from miracle_reader.episode import FORMAT_VERSIONS, channel_schema, fly_channel, fly_number

import schemas
from schemas.errors import ArtifactError, SchemaError
from stages.common.io.bulk_check import channels_valid, messages_valid
from stages.common.io.mcap_records import Grouped, grouped_records, mcap_records

__all__ = [
    "CHANNELS",
    "DecodedEpisode",
    "McapContents",
    "check_grouped",
    "check_messages",
    "collect_grouped",
    "decode_episode_metadata",
    "decode_messages",
    "episode_message",
    "fly_channel",
    "fly_number",
    "read_mcap",
]

TOPIC_TF, TOPIC_SCENE = "/tf", "/scene"
TOPIC_POSE, TOPIC_RAW, TOPIC_STIMULUS = "/participant/pose", "/participant/raw", "/stimulus/pose"
TOPIC_EPISODE = "/episode"
#: (topic, schema name, channel metadata), in channel-id order: the fixed channels the writer registers and
#: the reader accepts (FORMAT.md, "Channels"); the table is the reader's
#: (:data:`miracle_reader.episode.CHANNELS`). One fly channel per fly shown follows (:func:`fly_channel`).
CHANNELS: tuple[tuple[str, str, dict[str, str]], ...] = tuple(
    (topic, name, meta) for topic, (name, meta) in READER_CHANNELS.items()
)
_EXPECTED = {topic: name for topic, name, _ in CHANNELS}
_SCHEMA_NAMES = frozenset(_EXPECTED.values())
_RECORD_LIMIT = 256 * 2**20
_FILE_LIMIT = 2 * 2**30
#: Footer record (opcode 1 + length 8 + 8 + 8 + crc 4 bytes) and the closing magic (8 bytes).
_FOOTER_AND_MAGIC = 29 + 8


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


def _check_summary_crc(data: bytes) -> None:
    """The footer's CRC over the summary section (the stream reader checks only the data section).

    Episodes always have a summary; its CRC covers ``data[summary_start : footer + 25]``, i.e. up to and
    including the footer's ``summary_offset_start`` field (MCAP spec, "Footer").
    """
    if len(data) < _FOOTER_AND_MAGIC:
        raise ValueError("file too short for an MCAP footer")
    footer = len(data) - _FOOTER_AND_MAGIC
    summary_start, _offsets, crc = struct.unpack_from("<QQI", data, footer + 9)
    if not 0 < summary_start <= footer or crc == 0:
        raise ValueError("footer has no summary or no summary CRC")
    actual = zlib.crc32(data[summary_start : footer + 25])
    if actual != crc:
        raise ValueError(f"summary CRC mismatch (expected {crc}, computed {actual})")


def _collect(data: bytes) -> McapContents:
    contents = McapContents()
    append = contents.messages.append
    for record in mcap_records(data, _RECORD_LIMIT):
        if isinstance(record, Message):  # nearly every record: tested first (the classes are disjoint)
            append(record)
        else:
            _keep(contents, record)
    return contents


def _keep(contents: McapContents, record: object) -> None:
    """File a record that is not a Message into ``contents`` (other kinds are not kept)."""
    if isinstance(record, Schema):
        contents.schemas[record.id] = record
    elif isinstance(record, Channel):
        contents.channels[record.id] = record
    elif isinstance(record, Metadata):
        contents.metadata.append(record)
    elif isinstance(record, Attachment):
        contents.attachments.append(record)


def collect_grouped(data: bytes) -> tuple[McapContents, Grouped]:
    """The records of the MCAP file ``data`` as :func:`read_mcap` reads and checks them (every CRC, the
    same limits), with the messages grouped by channel id (:func:`stages.common.io.mcap_records.
    grouped_records`) and ``messages`` left empty. Damage raises whatever the reading raised: the
    caller (``miracle verify``'s fast path) then runs :func:`read_mcap`, which words the error."""
    if len(data) > _FILE_LIMIT:
        raise ValueError(f"larger than {_FILE_LIMIT // 2**20} MiB")
    _check_summary_crc(data)
    contents, grouped = McapContents(), Grouped()
    for record in grouped_records(data, _RECORD_LIMIT, grouped):
        _keep(contents, record)
    return contents, grouped


def read_mcap(path: Path) -> McapContents:
    """Every record of the MCAP at ``path``, with chunk, data-section and summary CRCs checked."""
    try:
        if Path(path).stat().st_size > _FILE_LIMIT:
            raise ValueError(f"larger than {_FILE_LIMIT // 2**20} MiB")
        data = Path(path).read_bytes()
        _check_summary_crc(data)
        return _collect(data)
    except FileNotFoundError as err:
        msg = f"{path}: episode file is missing; re-run `miracle ingest`"
        raise ArtifactError(msg) from err
    except Exception as err:  # untrusted bytes: zstd, struct, mcap, CRC, memory... all mean "damaged"
        msg = f"{path}: not a readable MCAP episode ({type(err).__name__}: {str(err)[:200]}); re-run ingest"
        raise ArtifactError(msg) from err


def _check_schemas(contents: McapContents, path: Path) -> dict[int, str]:
    names: dict[int, str] = {}
    for sid, schema in contents.schemas.items():
        if schema.name not in _SCHEMA_NAMES or schema.encoding != "jsonschema":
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
        want = channel_schema(channel.topic)
        if want is None or names.get(channel.schema_id) != want or channel.message_encoding != "json":
            msg = (
                f"{path}: unexpected channel {channel.topic!r}; not a MIRACLE episode of this format version"
            )
            raise ArtifactError(msg)
        topics[cid] = channel.topic
    return topics


def decode_episode_metadata(values: dict[str, str], path: Path) -> dict[str, Any]:
    """The ``episode`` metadata record's JSON-encoded values, decoded and checked against its schema (an
    episode of another format version is refused first, in one line)."""
    try:
        meta = {k: json.loads(v) for k, v in values.items()}
    except (ValueError, RecursionError) as err:
        msg = f"{path}: metadata 'episode' holds a value that is not JSON ({err}); the file is damaged"
        raise ArtifactError(msg) from err
    version = meta.get("format_version")
    if version not in FORMAT_VERSIONS:
        msg = (
            f"{path}: episode format version {version!r}; this MIRACLE reads version "
            f"{', '.join(map(str, FORMAT_VERSIONS))}: re-run `miracle ingest` on the raw data"
        )
        raise ArtifactError(msg)
    schemas.validate("miracle.episode", meta, f"{path} metadata 'episode'")
    return meta


def episode_message(meta: dict[str, Any]) -> dict[str, Any]:
    """The ``/episode`` message (``miracle.Episode``) of a decoded ``episode`` record: its main fields and
    the whole record as JSON, at t = 0 (FORMAT.md, "Channels")."""
    return {
        "timestamp": {"sec": 0, "nsec": 0},
        "episode_id": meta["episode_id"],
        "participant": meta["participant"],
        "session": meta["session"],
        "trial": meta["trial"],
        "block": meta["block"] or 0,
        "block_name": meta["block_name"],
        "scenario": meta["scenario"],
        "locomotion": meta["locomotion"],
        "goal_resolution": meta["goal_resolution"],
        "duration_s": meta["duration_s"],
        "rows": meta["rows"]["kept"],
        "metadata_json": json.dumps(meta, sort_keys=True, separators=(",", ":"), allow_nan=False),
    }


def _check_episode_message(decoded: DecodedEpisode, path: Path) -> None:
    messages = decoded.by_topic.get(TOPIC_EPISODE, [])
    if len(messages) != 1 or messages[0][0] != 0 or messages[0][1] != episode_message(decoded.meta):
        msg = f"{path}: the {TOPIC_EPISODE} message is missing or differs from the 'episode' metadata record"
        raise ArtifactError(msg)


def _decode_meta(contents: McapContents, path: Path) -> dict[str, Any]:
    records = [m for m in contents.metadata if m.name == "episode"]
    if len(records) != 1 or len(contents.metadata) != 1:
        msg = f"{path}: expected exactly one metadata record 'episode', found {len(contents.metadata)}"
        raise ArtifactError(msg)
    return decode_episode_metadata(records[0].metadata, path)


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
    expected = {t: channel_schema(t) or "" for t in by_topic}
    validators = {t: schemas.validator(expected[t]) for t in by_topic}
    for message in contents.messages:
        topic = topics.get(message.channel_id)
        if topic is None:
            msg = f"{path}: a message on unknown channel id {message.channel_id}; the file is damaged"
            raise ArtifactError(msg)
        try:
            obj = json.loads(message.data)
        except (ValueError, RecursionError) as err:  # RecursionError: JSON nested too deep
            msg = f"{path}: a {topic} message is not JSON ({err}); the file is damaged, re-run ingest"
            raise ArtifactError(msg) from err
        fast = _FAST.get(topic) or (_is_pose if fly_number(topic) is not None else None)
        if not (fast is not None and fast(obj)) and not validators[topic].is_valid(obj):
            schemas.validate(expected[topic], obj, f"{path} {topic} at {message.log_time} ns")
            raise SchemaError(f"{path} {topic}: message does not match its schema")  # pragma: no cover
        stamp = obj.get("timestamp") if type(obj) is dict else None
        if stamp is not None and stamp["sec"] * 1_000_000_000 + stamp["nsec"] != message.log_time:
            msg = f"{path}: a {topic} message's timestamp differs from its log_time; the file is damaged"
            raise ArtifactError(msg)
        by_topic[topic].append((message.log_time, obj))
    decoded = DecodedEpisode(by_topic, _decode_meta(contents, path))
    _check_episode_message(decoded, path)
    return decoded


def check_messages(contents: McapContents, path: Path, checked: Collection[int] = ()) -> dict[str, Any]:
    """The checks of :func:`decode_messages`, with the messages checked in bulk by channel
    (:mod:`stages.common.io.bulk_check`) and only ``/episode`` decoded; the decoded ``episode`` metadata.
    Anything the bulk check does not accept goes through :func:`decode_messages`, which words the error.
    ``checked``: pose channel ids :func:`stages.common.io.bulk_check.checked_poses` has proven valid."""
    topics = _check_channels(contents, _check_schemas(contents, path), path)
    if not messages_valid(contents.messages, topics, checked):
        return decode_messages(contents, path).meta
    episode = [
        (m.log_time, json.loads(m.data)) for m in contents.messages if topics[m.channel_id] == TOPIC_EPISODE
    ]
    decoded = DecodedEpisode({TOPIC_EPISODE: episode}, _decode_meta(contents, path))
    _check_episode_message(decoded, path)
    return decoded.meta


def check_grouped(
    contents: McapContents, grouped: Grouped, path: Path, checked: Collection[int] = ()
) -> dict[str, Any] | None:
    """:func:`check_messages` of the messages ``grouped`` by channel (:func:`collect_grouped`): the decoded
    ``episode`` metadata when every check passes, None when the bulk check does not accept a message (the
    caller then runs :func:`check_messages`, which finds and words the problem); raises as it does."""
    topics = _check_channels(contents, _check_schemas(contents, path), path)
    if not channels_valid(grouped, topics, checked):
        return None
    episode = [
        (log_time, json.loads(data))
        for cid, messages in grouped.items()
        if topics[cid] == TOPIC_EPISODE
        for log_time, data in messages
    ]
    decoded = DecodedEpisode({TOPIC_EPISODE: episode}, _decode_meta(contents, path))
    _check_episode_message(decoded, path)
    return decoded.meta
