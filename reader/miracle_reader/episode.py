"""One MIRACLE episode file (format version 3) decoded into numpy arrays and the raw DeFINE columns.

The episode contract is the dataset's ``docs/FORMAT.md``: channels ``/tf``, ``/scene``,
``/participant/pose`` (``foxglove.PoseInFrame``, one per kept row), ``/participant/raw``
(``miracle.RawRow``, one per kept row, the original text of every column), ``/stimulus/pose`` (the
*reconstructed* fly of the resolved goal, on the rows where it could be reconstructed), ``/episode`` (the
metadata as a message), then one ``/stimulus/fly_<n>/pose`` per fly shown in the trial (``n`` the DeFINE
goal number ``end_<n>`` it circles, in goal order; reconstructed), and one metadata record ``episode``
whose values are JSON-encoded strings.

What is checked here (no JSON Schema library needed): the MCAP's CRCs, the known channels with their
schemas and ``json`` encoding, one metadata record ``episode`` of a supported format version, pose times
starting at 0 and strictly increasing and equal to each message's own ``timestamp``, one raw row per pose
at the same time, stimulus and fly times a subset of the pose times, the fly channels those the metadata
lists, and the shape of every field read. The
MIRACLE pipeline's ``miracle verify`` checks more (every message against its JSON Schema, personal data).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from miracle_reader.errors import ReaderError
from miracle_reader.mcap_scan import McapScan, scan_mcap

__all__ = [
    "CHANNELS",
    "FORMAT_VERSIONS",
    "METADATA_NAME",
    "Episode",
    "decode_episode",
    "decode_metadata",
    "episode_from_topics",
    "exact_poses",
    "fly_channel",
    "fly_number",
]

#: Episode format versions this reader reads (docs/FORMAT.md, "Versions").
FORMAT_VERSIONS = (3,)
METADATA_NAME = "episode"
#: topic -> (schema name, channel metadata): the fixed channels of an episode of format 3, in channel-id
#: order; the fly channels (:func:`fly_channel`) follow them.
CHANNELS: dict[str, tuple[str, dict[str, str]]] = {
    "/tf": ("foxglove.FrameTransform", {}),
    "/scene": ("foxglove.SceneUpdate", {}),
    "/participant/pose": ("foxglove.PoseInFrame", {"frame_id": "room"}),
    "/participant/raw": ("miracle.RawRow", {}),
    "/stimulus/pose": ("foxglove.PoseInFrame", {"frame_id": "room", "reconstructed": "true"}),
    "/episode": ("miracle.Episode", {}),
}
_FLY_TOPIC = re.compile(r"/stimulus/fly_([1-9][0-9]{0,2})/pose")
_NS = 1_000_000_000


def fly_channel(number: int) -> tuple[str, str, dict[str, str]]:
    """``(topic, schema name, channel metadata)`` of the fly circling goal ``end_<number>`` (1-based)."""
    meta = {"frame_id": "room", "reconstructed": "true", "goal": f"end_{number}"}
    return f"/stimulus/fly_{number}/pose", "foxglove.PoseInFrame", meta


def fly_number(topic: str) -> int | None:
    """The goal number ``n`` of a fly topic ``/stimulus/fly_<n>/pose``, else None."""
    match = _FLY_TOPIC.fullmatch(topic)
    return int(match.group(1)) if match else None


def channel_schema(topic: str) -> str | None:
    """The schema name a topic of this format must have (None: not a channel of this format)."""
    if topic in CHANNELS:
        return CHANNELS[topic][0]
    return "foxglove.PoseInFrame" if fly_number(topic) is not None else None


_NUM = rb"(-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)"
_INT = rb"(0|[1-9][0-9]*)"
#: The exact bytes the episode writer gives a pose (``foxglove.PoseInFrame`` in frame ``room``, x and y
#: of the quaternion 0): matched whole, one message per line, or the message goes the slow JSON way.
_POSE = re.compile(
    rb'^\{"timestamp":\{"sec":' + _INT + rb',"nsec":' + _INT + rb'\},"frame_id":"room","pose":\{"position":'
    rb'\{"x":'
    + _NUM
    + rb',"y":'
    + _NUM
    + rb',"z":'
    + _NUM
    + rb'\},"orientation":\{"x":0\.0,"y":0\.0,"z":'
    + _NUM
    + rb',"w":'
    + _NUM
    + rb"\}\}\}$",
    re.MULTILINE,
)
_TEXT = rb'"([A-Za-z0-9_.+\- ]*)"'
_REPAIRED = rb'\[((?:"[a-z_]+"(?:,"[a-z_]+")*)?)\]'


@dataclass(frozen=True)
class Episode:
    """A read episode.

    ``t`` (N,) seconds from the first kept row; ``xy`` (N, 2) room-frame metres; ``yaw`` (N,) rad
    (counter-clockwise from +x); ``stimulus_xy`` (N, 2) the reconstructed stimulus, NaN where it could not
    be reconstructed (``stimulus_reconstructed`` is False there); ``row_index`` (N,) the 0-based data line
    of the source file; ``raw`` the original text of every source column (``{column: [N texts]}``, in
    the file's column order, ``time`` rebased to the episode start); ``repaired`` (N,) the repair reasons
    of each row, comma-separated ("" when none); ``meta`` the decoded ``episode`` metadata record.

    ``flies``: one ``(t (K,), xy (K, 2))`` pair per fly shown in the trial (every goal's fly in training,
    the active goal's only in a test block with one active goal), in the goal order of DeFINE's settings
    (``end_1, end_2, ...``), never in the order of the goal the person ended at; ``fly_goals`` the 0-based
    goal index of each (into ``meta["goals"]``). Every fly is *reconstructed* (DeFINE does not log it).
    ``stimulus_xy`` is the fly of the resolved goal (``meta["active_goal_index"]``): in training that is
    outcome information (where the person ended), kept for evaluation and viewers, not an observation.
    """

    path: Path
    meta: dict[str, Any]
    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray
    stimulus_xy: np.ndarray
    row_index: np.ndarray
    raw: dict[str, list[str]]
    repaired: list[str]
    flies: tuple[tuple[np.ndarray, np.ndarray], ...] = ()
    fly_goals: tuple[int, ...] = ()

    @property
    def stimulus_reconstructed(self) -> np.ndarray:
        """(N,) bool: whether the row has a (reconstructed, never measured) stimulus position."""
        return np.asarray(np.all(np.isfinite(self.stimulus_xy), axis=1), dtype=bool)

    @property
    def room_size_xy(self) -> tuple[float, float]:
        """The room's extent in the room frame ``(x, y)`` metres (DeFINE ``room_size`` width and depth)."""
        size = self.meta["room_size"]
        return float(size[0]), float(size[2])

    @property
    def layout(self) -> str:
        """The layout id (``meta["layout"]``): a hash of the goals, starts and room size, no personal data."""
        return str(self.meta["layout"])


def _yaw(qz: float, qw: float) -> float:
    """Yaw about +z of the quaternion ``(0, 0, qz, qw)``, wrapped to (-pi, pi] (libm's, to the last bit
    what the MIRACLE pipeline computes)."""
    yaw = 2.0 * math.atan2(qz, qw)
    return math.atan2(math.sin(yaw), math.cos(yaw))


def decode_metadata(records: list[tuple[str, dict[str, str]]], path: Path) -> dict[str, Any]:
    """The ``episode`` metadata record (one, JSON-encoded values) decoded; its format version checked."""
    found = [values for name, values in records if name == METADATA_NAME]
    if len(found) != 1:
        raise ReaderError(f"{path}: expected one metadata record {METADATA_NAME!r}, found {len(found)}")
    try:
        meta = {key: json.loads(value) for key, value in found[0].items()}
    except (ValueError, RecursionError) as err:
        raise ReaderError(
            f"{path}: metadata {METADATA_NAME!r} holds a value that is not JSON ({err})"
        ) from err
    version = meta.get("format_version")
    if version not in FORMAT_VERSIONS:
        supported = ", ".join(map(str, FORMAT_VERSIONS))
        raise ReaderError(
            f"{path}: episode format version {version!r}; this miracle_reader reads {supported} (an older "
            "dataset: re-run `miracle ingest` on its raw data; a newer one: use the reader shipped with it)"
        )
    return meta


def _by_topic(scan: McapScan, path: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic in CHANNELS}
    for cid, channel in scan.channels.items():
        want = channel_schema(channel.topic)
        if want is None or want != channel.schema_name or channel.message_encoding != "json":
            raise ReaderError(f"{path}: unexpected channel {channel.topic!r} ({channel.schema_name})")
        out[channel.topic] = scan.messages.get(cid, [])
    if set(scan.messages) - set(scan.channels):
        raise ReaderError(f"{path}: a message on an unknown channel; the file is damaged")
    return out


def _json_list(messages: list[tuple[int, bytes]], topic: str, path: Path) -> list[Any]:
    """Every message of a topic decoded with one ``json.loads`` call (much cheaper than one per message)."""
    try:
        decoded = json.loads(b"[" + b",".join(data for _, data in messages) + b"]")
    except (ValueError, RecursionError) as err:
        raise ReaderError(f"{path}: a {topic} message is not JSON ({err}); the file is damaged") from err
    return decoded if isinstance(decoded, list) else []


def _stamps_equal(log_times: np.ndarray, stamps: np.ndarray, topic: str, path: Path) -> None:
    if not np.array_equal(stamps[:, 0] * _NS + stamps[:, 1], log_times):
        raise ReaderError(
            f"{path}: a {topic} message's timestamp differs from its log time; the file is damaged"
        )


#: A pose channel decoded: ``(timestamps (N, 2) int64 sec and nsec, values (N, 5) x, y, z, q_z, q_w)``.
PoseArrays = tuple[np.ndarray, np.ndarray]


def exact_poses(messages: list[tuple[int, bytes]]) -> PoseArrays | None:
    """The pose channel's arrays when every message has the writer's exact form (one regular expression
    over all messages, the captured numbers read by one ``json.loads``), else None (never raises: a
    channel in another form goes the JSON way, where its problem is worded)."""
    joined = b"\n".join(data for _, data in messages)
    if joined.count(b"\n") != len(messages) - 1:  # a message holding a line break of its own
        return None
    rows = _POSE.findall(joined)
    if len(rows) != len(messages) or not rows:
        return None
    try:
        flat = json.loads(b"[" + b",".join(b",".join(row) for row in rows) + b"]")
        stamps = np.array([flat[0::7], flat[1::7]], dtype=np.int64).T
        values = np.array(flat, dtype=np.float64).reshape(-1, 7)[:, 2:]
    except (ValueError, OverflowError, RecursionError):
        return None
    return stamps, values


def _json_poses(messages: list[tuple[int, bytes]], topic: str, path: Path) -> PoseArrays:
    decoded = _json_list(messages, topic, path)
    try:
        rows = [
            (m["timestamp"]["sec"], m["timestamp"]["nsec"], p["x"], p["y"], p["z"], q["z"], q["w"])
            for m in decoded
            for p, q in ((m["pose"]["position"], m["pose"]["orientation"]),)
        ]
        values = np.array(rows, dtype=np.float64).reshape(-1, 7) if rows else np.zeros((0, 7))
    except (KeyError, TypeError, ValueError) as err:
        raise ReaderError(f"{path}: a {topic} message is not a foxglove.PoseInFrame ({err!r})") from err
    stamps = np.array([(int(r[0]), int(r[1])) for r in rows], dtype=np.int64).reshape(-1, 2)
    return stamps, values[:, 2:]


def _poses(
    messages: list[tuple[int, bytes]], topic: str, path: Path, decoded: dict[str, PoseArrays]
) -> tuple[np.ndarray, np.ndarray]:
    """``(log_times (N,), values (N, 5): x, y, z, q_z, q_w)`` of a pose channel (its arrays from
    ``decoded`` when the caller has run :func:`exact_poses` on these messages already)."""
    log_times = np.fromiter((ns for ns, _ in messages), dtype=np.int64, count=len(messages))
    arrays = decoded.get(topic) or exact_poses(messages) or _json_poses(messages, topic, path)
    stamps, values = arrays
    _stamps_equal(log_times, stamps, topic, path)
    return log_times, values


def _raw_template(first: bytes) -> re.Pattern[bytes] | None:
    """The expression matching raw rows with the columns of ``first`` in the writer's exact form."""
    try:
        columns = list(json.loads(first)["fields"])
    except (ValueError, KeyError, TypeError, RecursionError):
        return None
    if not all(re.fullmatch(r"[A-Za-z0-9_ ]+", c) for c in columns):
        return None
    fields = b",".join(b'"' + c.encode() + b'":' + _TEXT for c in columns)
    return re.compile(
        rb'^\{"timestamp":\{"sec":'
        + _INT
        + rb',"nsec":'
        + _INT
        + rb'\},"row_index":'
        + _INT
        + rb',"fields":\{'
        + fields
        + rb'\},"repaired":'
        + _REPAIRED
        + rb"\}$",
        re.MULTILINE,
    )


def _raw_by_template(messages: list[tuple[int, bytes]]) -> tuple[list[str], list[Any]] | None:
    template = _raw_template(messages[0][1]) if messages else None
    if template is None:
        return None
    joined = b"\n".join(data for _, data in messages)
    rows = template.findall(joined)
    if len(rows) != len(messages) or joined.count(b"\n") != len(messages) - 1:
        return None
    return list(json.loads(messages[0][1])["fields"]), rows


def _raw_rows(
    messages: list[tuple[int, bytes]], path: Path
) -> tuple[np.ndarray, np.ndarray, dict[str, list[str]], list[str]]:
    log_times = np.fromiter((ns for ns, _ in messages), dtype=np.int64, count=len(messages))
    fast = _raw_by_template(messages)
    if fast is not None:
        columns, rows = fast
        index = np.array([int(r[2]) for r in rows], dtype=np.int64)
        stamps = np.array([(int(r[0]), int(r[1])) for r in rows], dtype=np.int64).reshape(-1, 2)
        texts = list(zip(*rows, strict=True)) if rows else []
        raw = {c: [v.decode() for v in texts[3 + k]] for k, c in enumerate(columns)}
        repaired = [r[-1].decode().replace('"', "") for r in rows]
        _stamps_equal(log_times, stamps, "/participant/raw", path)
        return log_times, index, raw, repaired
    return _raw_rows_json(messages, log_times, path)


def _raw_rows_json(
    messages: list[tuple[int, bytes]], log_times: np.ndarray, path: Path
) -> tuple[np.ndarray, np.ndarray, dict[str, list[str]], list[str]]:
    rows = _json_list(messages, "/participant/raw", path)
    try:
        columns = list(rows[0]["fields"]) if rows else []
        raw = {c: [str(r["fields"][c]) for r in rows] for c in columns}
        index = np.array([r["row_index"] for r in rows], dtype=np.int64)
        stamps = np.array([(r["timestamp"]["sec"], r["timestamp"]["nsec"]) for r in rows], dtype=np.int64)
        repaired = [",".join(r["repaired"]) for r in rows]
        same_columns = all(len(r["fields"]) == len(columns) for r in rows)
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise ReaderError(f"{path}: a /participant/raw message is not a miracle.RawRow ({err!r})") from err
    if not same_columns:
        raise ReaderError(f"{path}: /participant/raw rows do not all hold the same columns")
    _stamps_equal(log_times, stamps.reshape(-1, 2), "/participant/raw", path)
    return log_times, index, raw, repaired


def decode_episode(data: bytes, path: Path) -> Episode:
    """The :class:`Episode` held in the episode file's bytes ``data`` (see the module docstring)."""
    scan = scan_mcap(data, path)
    meta = decode_metadata(scan.metadata, path)
    return episode_from_topics(meta, _by_topic(scan, path), path)


def episode_from_topics(
    meta: dict[str, Any],
    topics: dict[str, list[tuple[int, bytes]]],
    path: Path,
    decoded: dict[str, PoseArrays] | None = None,
) -> Episode:
    """The :class:`Episode` of decoded metadata and each topic's ``(log time ns, message bytes)`` in file
    order; the times and shapes are checked here (the MIRACLE pipeline's strict reader checks every
    record's schema first, then builds its episodes with this). ``decoded``: pose topics whose messages
    the caller has read with :func:`exact_poses` already (not read twice)."""
    decoded = decoded or {}
    times, pose = _poses(topics.get("/participant/pose", []), "/participant/pose", path, decoded)
    if len(times) == 0 or times[0] != 0 or np.any(np.diff(times) <= 0):
        raise ReaderError(f"{path}: pose times do not start at 0 and strictly increase; the file is damaged")
    raw_times, row_index, raw, repaired = _raw_rows(topics.get("/participant/raw", []), path)
    if not np.array_equal(raw_times, times):
        raise ReaderError(f"{path}: /participant/raw is not one row per pose at the pose's time")
    at, stim = _on_poses(times, topics.get("/stimulus/pose", []), "/stimulus/pose", path, decoded)
    stimulus = np.full((len(times), 2), np.nan)
    stimulus[at] = stim[:, :2]
    flies, goals = _flies(meta, times, topics, path, decoded)
    yaw = np.array([_yaw(qz, qw) for qz, qw in pose[:, 3:5].tolist()], dtype=np.float64)
    return Episode(
        path, meta, times / 1e9, pose[:, :2].copy(), yaw, stimulus, row_index, raw, repaired, flies, goals
    )


def _on_poses(
    times: np.ndarray,
    messages: list[tuple[int, bytes]],
    topic: str,
    path: Path,
    decoded: dict[str, PoseArrays],
) -> tuple[np.ndarray, np.ndarray]:
    """``(row of each message (K,), values (K, 5))`` of a stimulus channel whose times are pose times."""
    stim_times, stim = _poses(messages, topic, path, decoded)
    at = np.searchsorted(times, stim_times)
    if np.any(at >= len(times)) or not np.array_equal(times[np.minimum(at, len(times) - 1)], stim_times):
        raise ReaderError(f"{path}: a {topic} message has no participant pose at its time")
    if np.any(np.diff(at) <= 0):
        raise ReaderError(f"{path}: {topic} has two messages at one time; the file is damaged")
    return at, stim


def _flies(
    meta: dict[str, Any],
    times: np.ndarray,
    topics: dict[str, list[tuple[int, bytes]]],
    path: Path,
    decoded: dict[str, PoseArrays],
) -> tuple[tuple[tuple[np.ndarray, np.ndarray], ...], tuple[int, ...]]:
    """Each fly channel's ``(t, xy)`` in goal order, checked against the flies the metadata lists."""
    try:
        listed = [int(fly["goal_index"]) for fly in meta["stimulus"]["flies"]]
    except (KeyError, TypeError, ValueError) as err:
        raise ReaderError(f"{path}: metadata 'episode' lacks stimulus.flies ({err!r})") from err
    found = sorted(n - 1 for n in (fly_number(topic) for topic in topics) if n is not None)
    if found != listed:
        raise ReaderError(
            f"{path}: fly channels for goals {found}, metadata lists flies {listed}; the file is damaged"
        )
    flies = []
    for goal in listed:
        topic = fly_channel(goal + 1)[0]
        at, values = _on_poses(times, topics[topic], topic, path, decoded)
        flies.append((times[at] / 1e9, values[:, :2].copy()))
    return tuple(flies), tuple(listed)
