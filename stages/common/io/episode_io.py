"""The episode format's one writer and one reader; docs/FORMAT.md is the contract they implement.

An episode is an MCAP file (zstd chunks of fixed size, ``json`` messages, ``jsonschema`` schemas loaded
from ``schemas/json``) with the channels ``/tf``, ``/scene``, ``/participant/pose``, ``/participant/raw``,
``/stimulus/pose``, ``/episode`` and one metadata record ``episode`` whose values are JSON-encoded
strings, then one ``/stimulus/fly_<n>/pose`` per fly shown (``n`` the goal number it circles, in goal
order). Nothing in the bytes depends on the clock or the machine: the same :class:`EpisodeData` always
gives the same file.

Readers trust nothing: every schema record must equal this version's ``schemas/`` file, every message and
the decoded metadata must validate, and times must increase. Errors are :class:`ArtifactError` (unreadable,
tampered, inconsistent) or :class:`SchemaError` (a record breaks its schema), naming the file.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from functools import lru_cache
from io import BytesIO
from itertools import chain, count, repeat
from pathlib import Path
from typing import Any

import numpy as np
from miracle_reader.episode import Episode, PoseArrays, channel_schema, episode_from_topics
from miracle_reader.errors import ReaderError

import schemas
from schemas.errors import ArtifactError, InputError
from stages.common.io.atomic import atomic_write_bytes, atomic_write_json
from stages.common.io.bulk_check import checked_poses
from stages.common.io.episode_contents import (
    CHANNELS,
    TOPIC_EPISODE,
    TOPIC_POSE,
    TOPIC_RAW,
    TOPIC_SCENE,
    TOPIC_STIMULUS,
    TOPIC_TF,
    McapContents,
    check_grouped,
    check_messages,
    episode_message,
    fly_channel,
    read_mcap,
)
from stages.common.io.episode_messages import (
    ROOM_FRAME,
    WORLD_FRAME,
    encode_json,
    encode_raw_rows,
    encode_transform,
    format_rows,
    pose_template,
)
from stages.common.io.hashing import sha256_bytes
from stages.common.io.mcap_records import Grouped
from stages.common.io.mcap_writer import McapWriter

__all__ = [
    "CHANNELS",
    "FORMAT_VERSION",
    "MANIFEST_NAME",
    "METADATA_NAME",
    "Episode",
    "EpisodeData",
    "FlyRows",
    "McapContents",
    "encode_episode",
    "episode_from_contents",
    "episode_from_grouped",
    "episode_id",
    "read_episode",
    "read_manifest",
    "read_mcap",
    "write_episode",
    "write_manifest",
]

FORMAT_VERSION = 3
METADATA_NAME = "episode"
MANIFEST_NAME = "manifest.json"
CHUNK_SIZE = 1 << 20
#: Decimals written for the pose quaternion (yaw within 2e-9 rad) and the reconstructed fly (1 um).
QUATERNION_DECIMALS = 9
STIMULUS_DECIMALS = 6
LIBRARY = f"miracle-episode/{FORMAT_VERSION}"


def episode_id(participant: str, session: int, trial: int) -> str:
    """File stem ``<participant>_S<sss>_T<ttt>`` (FORMAT.md, "Layout")."""
    return f"{participant}_S{session:03d}_T{trial:03d}"


@dataclass(frozen=True)
class FlyRows:
    """One fly shown in the trial, at the episode's rows: ``goal_index`` (0-based, the goal ``end_<n>`` it
    circles is ``n = goal_index + 1``), ``xy (N, 2)`` (NaN rows are not written), ``z`` its height (one
    value, or (N,) per row)."""

    goal_index: int
    xy: np.ndarray
    z: float | np.ndarray


@dataclass(frozen=True)
class EpisodeData:
    """Everything an episode file holds, as the writer takes it.

    ``t`` (N,) seconds since the first kept row (``t[0] == 0``, strictly increasing); ``xy`` (N, 2) and
    ``yaw`` (N,) the participant's room-frame pose; ``stimulus_xy`` (N, 2) the reconstructed fly (NaN rows
    are not written) and ``stimulus_z`` its height (one value, or (N,) per row); ``raw_columns`` the source
    header and ``raw_texts`` each row's fields as text in that order (``time`` rebased); ``row_index`` the
    source line of each row; ``repaired`` the repair reasons per row; ``scene`` a ``foxglove.SceneUpdate``;
    ``flies`` every fly shown, in goal order (each its own channel; the metadata's ``stimulus.flies`` lists
    the same goals).
    """

    meta: dict[str, Any]
    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray
    stimulus_xy: np.ndarray
    stimulus_z: float | np.ndarray
    raw_columns: tuple[str, ...]
    raw_texts: tuple[tuple[str, ...], ...]
    row_index: np.ndarray
    repaired: tuple[tuple[str, ...], ...]
    scene: dict[str, Any]
    flies: tuple[FlyRows, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.t)
        goals = [f.goal_index for f in self.flies]
        if goals != sorted(set(goals)) or any(g < 0 for g in goals):
            raise ValueError(f"EpisodeData.flies must be in goal order, each goal once, got goals {goals}")
        for fly in self.flies:
            if fly.xy.shape != (n, 2) or np.shape(fly.z) not in ((), (n,)) or not np.all(np.isfinite(fly.z)):
                msg = f"EpisodeData.flies: goal {fly.goal_index}'s fly has shape {fly.xy.shape}, not {(n, 2)}"
                raise ValueError(msg)
        shapes = {
            "xy": (self.xy.shape, (n, 2)),
            "yaw": (self.yaw.shape, (n,)),
            "stimulus_xy": (self.stimulus_xy.shape, (n, 2)),
            "row_index": (self.row_index.shape, (n,)),
            "raw_texts": ((len(self.raw_texts),), (n,)),
            "repaired": ((len(self.repaired),), (n,)),
        }
        for name, (got, want) in shapes.items():
            if got != want:
                msg = f"EpisodeData.{name} has shape {got}, expected {want} (t has {n} rows)"
                raise ValueError(msg)
        if n == 0 or self.t[0] != 0.0 or np.any(np.diff(self.t) <= 0):
            msg = f"EpisodeData.t must start at 0 and strictly increase ({n} rows)"
            raise ValueError(msg)
        if not (
            np.all(np.isfinite(self.xy))
            and np.all(np.isfinite(self.yaw))
            and np.all(np.isfinite(self.stimulus_z))
            and np.shape(self.stimulus_z) in ((), (n,))
        ):
            msg = "EpisodeData.xy/yaw/stimulus_z hold NaN or inf, or stimulus_z is neither a value nor (N,)"
            raise ValueError(msg)


def _metadata_record(meta: dict[str, Any], where: str) -> dict[str, str]:
    schemas.validate("miracle.episode", meta, where)
    dumps = json.dumps
    return {k: dumps(meta[k], sort_keys=True, separators=(",", ":"), allow_nan=False) for k in sorted(meta)}


@lru_cache(maxsize=512)
def _scene_ok(encoded: bytes) -> bool:
    """Whether an encoded scene is a valid ``foxglove.SceneUpdate`` (memoised on the exact bytes: the
    scenes of one session repeat, and validating one costs milliseconds)."""
    return bool(schemas.validator("foxglove.SceneUpdate").is_valid(json.loads(encoded)))


Message = tuple[int, int, bytes, int, int]


def _stimulus_rows(channel: int, times: np.ndarray, xy: np.ndarray, z: float | np.ndarray) -> list[Message]:
    """A stimulus channel's messages (``foxglove.PoseInFrame`` in ``room``, orientation identity) on the rows
    where ``xy`` is finite; x, y and the height rounded to :data:`STIMULUS_DECIMALS`."""
    n = len(times)
    height = np.broadcast_to(np.asarray(z, dtype=np.float64), (n,))
    values = np.column_stack((np.round(xy, STIMULUS_DECIMALS), np.round(height, STIMULUS_DECIMALS)))
    known = np.flatnonzero(np.all(np.isfinite(values[:, :2]), axis=1))
    at = times[known]
    x, y, h = (values[known, c].tolist() for c in range(3))
    rows = zip(
        (at // 1_000_000_000).tolist(), (at % 1_000_000_000).tolist(), x, y, h, repeat(0.0), repeat(1.0)
    )
    texts = format_rows(pose_template(ROOM_FRAME), rows, len(known))
    return list(zip(repeat(channel), at.tolist(), texts, at.tolist(), count(), strict=False))


def _row_messages(data: EpisodeData, ids: tuple[int, ...]) -> list[Message]:
    """Each row's pose, raw row, (when reconstructed) fly of the resolved goal and every fly shown, as
    ``(channel, log time, data, publish time, sequence)`` in file order; sequences count per channel.
    ``ids``: the pose, raw, stimulus and then each fly's channel. Every channel's rows are formatted at
    once."""
    pose_id, raw_id, stim_id, *fly_ids = ids
    template = pose_template(ROOM_FRAME)
    times = np.round(data.t * 1e6).astype(np.int64) * 1000
    n, ns = len(times), times.tolist()
    # rounded (FORMAT.md): short decimals are several times cheaper to write than full doubles
    qzs = np.round(np.sin(data.yaw / 2.0), QUATERNION_DECIMALS).tolist()
    qws = np.round(np.cos(data.yaw / 2.0), QUATERNION_DECIMALS).tolist()
    secs, nsecs = (times // 1_000_000_000).tolist(), (times % 1_000_000_000).tolist()
    xs, ys = data.xy[:, 0].tolist(), data.xy[:, 1].tolist()
    poses = format_rows(template, zip(secs, nsecs, xs, ys, repeat(0.0), qzs, qws), n)
    raws = encode_raw_rows(ns, data.row_index.tolist(), data.raw_columns, data.raw_texts, data.repaired)
    per_row: list[list[Message]] = [
        _stimulus_rows(stim_id, times, data.stimulus_xy, data.stimulus_z),
        *(_stimulus_rows(cid, times, fly.xy, fly.z) for cid, fly in zip(fly_ids, data.flies, strict=True)),
    ]
    rows: list[list[Message]] = [
        list(zip(repeat(pose_id), ns, poses, ns, range(n), strict=False)),
        list(zip(repeat(raw_id), ns, raws, ns, range(n), strict=False)),
        *per_row,
    ]
    if all(len(channel) == n for channel in rows):
        return list(chain.from_iterable(zip(*rows, strict=True)))
    out: list[Message] = []
    heads = [0] * len(rows)
    for t in ns:  # a channel's messages at each row's time, in channel order
        for c, channel in enumerate(rows):
            if heads[c] < len(channel) and channel[heads[c]][1] == t:
                out.append(channel[heads[c]])
                heads[c] += 1
    return out


def encode_episode(data: EpisodeData) -> bytes:
    """The MCAP bytes of ``data`` (deterministic). The metadata, the scene and the first message of each
    per-row channel are schema-validated here; the per-row encoders are fixed templates."""
    where = f"episode {data.meta.get('episode_id', '?')}"
    record = _metadata_record(data.meta, where)
    scene = encode_json(data.scene)
    if not _scene_ok(scene):
        schemas.validate("foxglove.SceneUpdate", data.scene, f"{where} /scene")
    buf = BytesIO()
    writer = McapWriter(buf, chunk_size=CHUNK_SIZE)  # the bytes of mcap's Writer (chunked, zstd, CRCs)
    writer.start(profile="", library=LIBRARY)
    schema_ids: dict[str, int] = {}
    channel_ids: dict[str, int] = {}
    flies = [fly_channel(fly.goal_index + 1) for fly in data.flies]
    for topic, name, channel_meta in (*CHANNELS, *flies):
        if name not in schema_ids:
            schema_ids[name] = writer.register_schema(name, "jsonschema", schemas.schema_bytes(name))
        channel_ids[topic] = writer.register_channel(topic, "json", schema_ids[name], dict(channel_meta))
    writer.add_message(channel_ids[TOPIC_TF], 0, encode_transform(0, WORLD_FRAME, ROOM_FRAME), 0, 0)
    writer.add_message(channel_ids[TOPIC_SCENE], 0, scene, 0, 0)
    pose_id, raw_id, stim_id = channel_ids[TOPIC_POSE], channel_ids[TOPIC_RAW], channel_ids[TOPIC_STIMULUS]
    writer.add_message(channel_ids[TOPIC_EPISODE], 0, encode_json(episode_message(data.meta)), 0, 0)
    rows = _row_messages(data, (pose_id, raw_id, stim_id, *(channel_ids[topic] for topic, _, _ in flies)))
    schemas.validate("foxglove.PoseInFrame", json.loads(rows[0][2]), f"{where} {TOPIC_POSE}")
    schemas.validate("miracle.RawRow", json.loads(rows[1][2]), f"{where} {TOPIC_RAW}")
    writer.add_messages(rows)
    writer.add_metadata(METADATA_NAME, record)
    writer.finish()
    return buf.getvalue()


def write_episode(path: Path, data: EpisodeData) -> str:
    """Atomically write ``data`` to ``path``; return the file's SHA-256 (hex)."""
    blob = encode_episode(data)
    atomic_write_bytes(path, blob)
    return sha256_bytes(blob)


def read_episode(path: Path) -> Episode:
    """Read and fully check the episode at ``path`` (see the module docstring)."""
    path = Path(path)
    return episode_from_contents(path, read_mcap(path))


def episode_from_contents(path: Path, contents: McapContents) -> Episode:
    """Check the records of an episode read by :func:`read_mcap` against this version's schemas, then build
    its :class:`Episode` with the reader's own decoder (:mod:`miracle_reader.episode`, one source)."""
    by_channel: dict[int, list[tuple[int, bytes]]] = {cid: [] for cid in contents.channels}
    for message in contents.messages:
        if message.channel_id in by_channel:  # check_messages refuses any unknown channel
            by_channel[message.channel_id].append((message.log_time, message.data))
    # each pose channel's one pass, shared by the schema check and the reader's decoder
    decoded = _checked_poses(contents, by_channel)
    meta = check_messages(contents, path, checked=decoded)
    topics: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic, _, _ in CHANNELS}
    if len({channel.topic for channel in contents.channels.values()}) == len(contents.channels):
        topics |= {channel.topic: by_channel[cid] for cid, channel in contents.channels.items()}
    else:  # two channels on one topic: their messages in file order, as one topic
        topics |= {channel.topic: [] for channel in contents.channels.values()}
        for message in contents.messages:
            topics[contents.channels[message.channel_id].topic].append((message.log_time, message.data))
    arrays = {contents.channels[cid].topic: found for cid, found in decoded.items()}
    try:
        return episode_from_topics(meta, topics, path, arrays)
    except ReaderError as err:
        msg = f"{err}; re-run ingest"
        raise ArtifactError(msg) from err


def episode_from_grouped(
    path: Path, contents: McapContents, grouped: Grouped
) -> tuple[Episode, frozenset[int]] | None:
    """:func:`episode_from_contents` of an episode read by :func:`stages.common.io.episode_contents.
    collect_grouped` (messages grouped by channel id, none regrouped or turned into records): the same
    checks and the same :class:`Episode`, with the ids of the pose channels whose every message has the
    reader's exact form (:func:`miracle_reader.episode.exact_poses`). None where this path does not decide
    (a message the bulk check does not accept, on an unknown channel, or two channels on one topic): the
    caller then runs :func:`episode_from_contents`, which finds and words the problem. Raises as it does."""
    if set(grouped) - set(contents.channels):
        return None
    if len({channel.topic for channel in contents.channels.values()}) != len(contents.channels):
        return None
    by_channel = {cid: grouped.get(cid, []) for cid in contents.channels}
    decoded = _checked_poses(contents, by_channel)
    meta = check_grouped(contents, grouped, path, checked=decoded)
    if meta is None:
        return None
    topics: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic, _, _ in CHANNELS}
    topics |= {channel.topic: by_channel[cid] for cid, channel in contents.channels.items()}
    arrays = {contents.channels[cid].topic: found for cid, found in decoded.items()}
    try:
        return episode_from_topics(meta, topics, path, arrays), frozenset(decoded)
    except ReaderError as err:
        msg = f"{err}; re-run ingest"
        raise ArtifactError(msg) from err


def _checked_poses(
    contents: McapContents, by_channel: dict[int, list[tuple[int, bytes]]]
) -> dict[int, PoseArrays]:
    """Channel id -> arrays of each pose channel :func:`checked_poses` proves valid (the only channel on
    its topic, so its arrays are the topic's)."""
    counts = Counter(channel.topic for channel in contents.channels.values())
    found = {}
    for cid, channel in contents.channels.items():
        if counts[channel.topic] == 1 and channel_schema(channel.topic) == "foxglove.PoseInFrame":
            arrays = checked_poses(by_channel[cid])
            if arrays is not None:
                found[cid] = arrays
    return found


def read_manifest(dataset: Path) -> dict[str, Any]:
    """``dataset/manifest.json``, parsed and validated against ``miracle.manifest``."""
    path = Path(dataset) / MANIFEST_NAME
    try:
        manifest: dict[str, Any] = json.loads(path.read_bytes())
    except FileNotFoundError as err:
        msg = f"{path}: no manifest; is {dataset} a dataset written by `miracle ingest`?"
        raise ArtifactError(msg) from err
    except (OSError, ValueError, RecursionError) as err:  # RecursionError: JSON nested too deep
        msg = f"{path}: unreadable manifest ({err}); re-run `miracle ingest` to rewrite it"
        raise ArtifactError(msg) from err
    version = manifest.get("format_version") if isinstance(manifest, dict) else None
    if isinstance(version, int) and version != FORMAT_VERSION:
        msg = (
            f"{path}: dataset format version {version}; this MIRACLE reads version {FORMAT_VERSION}: re-run "
            "`miracle ingest` on the raw data into a new --out"
        )
        raise ArtifactError(msg)
    schemas.validate("miracle.manifest", manifest, str(path))
    return manifest


def write_manifest(dataset: Path, manifest: dict[str, Any]) -> None:
    """Validate ``manifest`` and write it atomically as canonical JSON (episodes sorted by path)."""
    path = Path(dataset) / MANIFEST_NAME
    manifest = {**manifest, "episodes": sorted(manifest.get("episodes", []), key=lambda e: e["path"])}
    schemas.validate("miracle.manifest", manifest, str(path))
    if not Path(dataset).is_dir():
        msg = f"{dataset}: dataset folder does not exist; create it (ingest does) before writing the manifest"
        raise InputError(msg)
    atomic_write_json(path, manifest)
