"""JSON encoding of the episode channels' messages (docs/FORMAT.md, "Channels").

Encoders are plain string templates: for finite floats ``repr`` is exactly what ``json.dumps`` writes, so
the bytes equal ``json.dumps(msg, separators=(",", ":"))`` while costing a fraction of it (the ingest
benchmark depends on this). tests/stages/common/test_episode_io.py checks that equality; readers validate
every message against its schema.

Heading (FORMAT.md): yaw ``psi`` about +z is stored as the quaternion ``(0, 0, sin(psi/2), cos(psi/2))``
and decoded as ``psi = 2 atan2(q_z, q_w)``.
"""

from __future__ import annotations

import itertools
import json
import json.encoder
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = [
    "ROOM_FRAME",
    "WORLD_FRAME",
    "encode_json",
    "encode_pose",
    "encode_raw_row",
    "encode_raw_rows",
    "encode_transform",
    "format_rows",
    "ns_to_stamp",
    "pose_template",
    "seconds_to_ns",
    "yaw_from_quaternion",
    "yaw_quaternion",
]

ROOM_FRAME = "room"
WORLD_FRAME = "world"
_NS = 1_000_000_000
#: ``json.dumps`` of one string with ``ensure_ascii=False`` (the C encoder when available).
_encode_string = json.encoder.encode_basestring
#: Text that needs no JSON escaping (and holds no ``%``), so it can go into a template as it is.
_SAFE_TEXT = re.compile(r"[A-Za-z0-9_.+\- ]*")


def seconds_to_ns(seconds: float) -> int:
    """Nanoseconds of ``seconds`` rounded to the microsecond (DeFINE logs at most millisecond times)."""
    return round(seconds * 1_000_000) * 1000


def ns_to_stamp(ns: int) -> dict[str, int]:
    """``{sec, nsec}`` of a non-negative nanosecond count."""
    return {"sec": ns // _NS, "nsec": ns % _NS}


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of a rotation by ``yaw`` radians about +z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def yaw_from_quaternion(q: Mapping[str, float]) -> float:
    """Yaw about +z of a quaternion ``{x, y, z, w}`` (``2 atan2(z, w)``, wrapped to (-pi, pi])."""
    yaw = 2.0 * math.atan2(q["z"], q["w"])
    return math.atan2(math.sin(yaw), math.cos(yaw))


def pose_template(frame_id: str) -> str:
    """A ``%``-format string of a ``foxglove.PoseInFrame`` in ``frame_id`` taking
    ``(sec, nsec, x, y, z, q_z, q_w)``; every float must be a finite Python ``float``."""
    frame = json.dumps(frame_id).replace("%", "%%")
    return (
        '{"timestamp":{"sec":%d,"nsec":%d},"frame_id":'
        + frame
        + ',"pose":{"position":{"x":%r,"y":%r,"z":%r},'
        '"orientation":{"x":0.0,"y":0.0,"z":%r,"w":%r}}}'
    )


def encode_pose(ns: int, frame_id: str, position: tuple[float, float, float], yaw: float) -> bytes:
    """A ``foxglove.PoseInFrame`` message at ``ns`` (nanoseconds since the episode start)."""
    values = (*position, yaw)
    if not all(math.isfinite(v) for v in values):
        msg = f"non-finite pose {values!r} cannot be written as JSON; drop the row before encoding"
        raise ValueError(msg)
    _, _, qz, qw = yaw_quaternion(yaw)
    x, y, z = (float(v) for v in position)
    return (pose_template(frame_id) % (ns // _NS, ns % _NS, x, y, z, qz, qw)).encode()


def encode_raw_row(ns: int, row_index: int, fields: Mapping[str, str], repaired: Sequence[str]) -> bytes:
    """A ``miracle.RawRow`` message: the row's columns as text (``time`` already rebased by the caller)."""
    enc = _encode_string
    body = ",".join([enc(k) + ":" + enc(v) for k, v in fields.items()])
    fixes = ",".join([enc(r) for r in sorted(repaired)])
    return (
        f'{{"timestamp":{{"sec":{ns // _NS},"nsec":{ns % _NS}}},"row_index":{row_index},'
        f'"fields":{{{body}}},"repaired":[{fixes}]}}'
    ).encode()


def format_rows(template: str, rows: Iterable[Sequence[object]], n: int) -> list[bytes]:
    """``[(template % row).encode() for row in rows]`` (``n`` rows) in one formatting call: the templates are
    joined by newlines, which no compact JSON text holds, and the result split again."""
    if n == 0:
        return []
    flat = tuple(itertools.chain.from_iterable(rows))
    return ("\n".join(itertools.repeat(template, n)) % flat).encode().split(b"\n")


def encode_raw_rows(
    ns: Sequence[int],
    row_index: Sequence[int],
    columns: Sequence[str],
    texts: Sequence[Sequence[str]],
    repaired: Sequence[Sequence[str]],
) -> list[bytes]:
    """:func:`encode_raw_row` for every row; a ``%`` template when no text needs JSON escaping."""
    if not _SAFE_TEXT.fullmatch("".join(itertools.chain.from_iterable(texts))):
        return [
            encode_raw_row(n, r, dict(zip(columns, row, strict=True)), fix)
            for n, r, row, fix in zip(ns, row_index, texts, repaired, strict=True)
        ]
    names = [_encode_string(c).replace("%", "%%") for c in columns]
    template = (
        '{"timestamp":{"sec":%d,"nsec":%d},"row_index":%d,"fields":{'
        + ",".join(f'{name}:"%s"' for name in names)
        + '},"repaired":[%s]}'
    )
    fix_text: dict[tuple[str, ...], str] = {}
    for fix in repaired:
        key = tuple(fix)
        if key not in fix_text:
            fix_text[key] = ",".join(_encode_string(f) for f in sorted(key))
    fixes = [fix_text[tuple(fix)] for fix in repaired]
    columns_text = list(zip(*texts, strict=True)) if texts else [() for _ in columns]
    secs, nsecs = [n // _NS for n in ns], [n % _NS for n in ns]
    return format_rows(template, zip(secs, nsecs, row_index, *columns_text, fixes, strict=True), len(ns))


def encode_transform(ns: int, parent: str, child: str) -> bytes:
    """An identity ``foxglove.FrameTransform`` from ``parent`` to ``child``."""
    return encode_json(
        {
            "timestamp": ns_to_stamp(ns),
            "parent_frame_id": parent,
            "child_frame_id": child,
            "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
            "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        }
    )


def encode_json(message: Any) -> bytes:
    """Compact, key-order-preserving JSON of ``message`` (NaN refused)."""
    return json.dumps(message, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode()
