"""Each validation episode as an MCAP in the human episodes' conventions (docs/FORMAT.md).

Channels (``json`` messages, ``jsonschema`` schemas from ``schemas/json``), frame ``room``:

- ``/tf`` (``foxglove.FrameTransform``, t=0): ``world`` -> ``room``, identity;
- ``/scene`` (``foxglove.SceneUpdate``, t=0): ``walls`` (cubes), ``obstacles``, ``goals`` (the goal
  circle), ``light`` (a sphere), ``start`` (an arrow);
- ``/robot/pose`` (``foxglove.PoseInFrame``, 20 Hz): the trunk, ``(x, y, z)``, orientation from yaw;
- ``/robot/command`` (``miracle.VelocityCommand``, 10 Hz): the navigator's command, its mode, and
  whether the light was seen;
- ``/robot/plan`` (``foxglove.SceneUpdate``, per plan): the policy's waypoints as a line strip;
- ``/stimulus/pose`` (``foxglove.PoseInFrame``, t=0): the light's true position.

Metadata record ``go1_episode``: ``scenario`` and ``result``, each a JSON-encoded string. Nothing depends
on the clock: the same episode gives the same bytes.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np
from mcap.writer import CompressionType, Writer

import schemas
from stages.common.io.atomic import atomic_write_bytes
from stages.common.io.episode_messages import (
    ROOM_FRAME,
    WORLD_FRAME,
    encode_json,
    encode_pose,
    encode_transform,
    ns_to_stamp,
    seconds_to_ns,
    yaw_quaternion,
)
from stages.validate_go1.episode import EpisodeResult, Trace
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.scene import WALL_HEIGHT, WALL_THICKNESS

__all__ = ["CHANNELS", "encode_run", "scene_update", "write_run"]

CHANNELS: tuple[tuple[str, str], ...] = (
    ("/tf", "foxglove.FrameTransform"),
    ("/scene", "foxglove.SceneUpdate"),
    ("/robot/pose", "foxglove.PoseInFrame"),
    ("/robot/command", "miracle.VelocityCommand"),
    ("/robot/plan", "foxglove.SceneUpdate"),
    ("/stimulus/pose", "foxglove.PoseInFrame"),
)
_EMPTY = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> dict[str, Any]:
    qx, qy, qz, qw = yaw_quaternion(yaw)
    return {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}


def _color(r: float, g: float, b: float, a: float = 1.0) -> dict[str, float]:
    return {"r": r, "g": g, "b": b, "a": a}


def _entity(ns: int, name: str, **primitives: list[dict[str, Any]]) -> dict[str, Any]:
    entity: dict[str, Any] = {
        "timestamp": ns_to_stamp(ns),
        "frame_id": ROOM_FRAME,
        "id": name,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [],
    }
    entity.update({k: primitives.get(k, []) for k in _EMPTY})
    return entity


def _cube(x: float, y: float, sx: float, sy: float, color: dict[str, float]) -> dict[str, Any]:
    return {
        "pose": _pose(x, y, WALL_HEIGHT / 2),
        "size": {"x": sx, "y": sy, "z": WALL_HEIGHT},
        "color": color,
    }


def scene_update(s: Scenario) -> dict[str, Any]:
    """The ``/scene`` message: walls, obstacles, goal circle, light and start."""
    w, h, t = s.room_size[0], s.room_size[1], WALL_THICKNESS
    grey = _color(0.7, 0.72, 0.75)
    walls = [
        _cube(w / 2 + t / 2, 0.0, t, h + 2 * t, grey),
        _cube(-w / 2 - t / 2, 0.0, t, h + 2 * t, grey),
        _cube(0.0, h / 2 + t / 2, w, t, grey),
        _cube(0.0, -h / 2 - t / 2, w, t, grey),
    ]
    brown = _color(0.5, 0.35, 0.25)
    obstacles = [_cube(cx, cy, 2 * hx, 2 * hy, brown) for cx, cy, hx, hy in s.obstacles]
    goal = {
        "pose": _pose(s.goal[0], s.goal[1], 0.001),
        "size": {"x": 2 * s.goal_radius, "y": 2 * s.goal_radius, "z": 0.002},
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": _color(0.2, 0.8, 0.3, 0.8),
    }
    light = {
        "pose": _pose(*s.light),
        "size": {"x": 0.12, "y": 0.12, "z": 0.12},
        "color": _color(1.0, 0.9, 0.4),
    }
    start = {
        "pose": _pose(s.start[0], s.start[1], 0.05, s.start[2]),
        "shaft_length": 0.3,
        "shaft_diameter": 0.04,
        "head_length": 0.1,
        "head_diameter": 0.08,
        "color": _color(0.2, 0.4, 0.9),
    }
    entities = [
        _entity(0, "walls", cubes=walls),
        _entity(0, "goals", cylinders=[goal]),
        _entity(0, "light", spheres=[light]),
        _entity(0, "start", arrows=[start]),
    ]
    if obstacles:
        entities.insert(1, _entity(0, "obstacles", cubes=obstacles))
    return {"deletions": [], "entities": entities}


def _plan_update(ns: int, waypoints: np.ndarray) -> dict[str, Any]:
    line = {
        "type": 0,
        "pose": _pose(0.0, 0.0, 0.0),
        "thickness": 0.04,
        "scale_invariant": False,
        "points": [{"x": float(x), "y": float(y), "z": 0.02} for x, y in waypoints],
        "color": _color(0.9, 0.3, 0.2),
        "colors": [],
        "indices": [],
    }
    return {"deletions": [], "entities": [_entity(ns, "plan", lines=[line])]}


def _command(ns: int, twist: tuple[float, float, float], mode: str, visible: bool) -> bytes:
    return encode_json(
        {
            "timestamp": ns_to_stamp(ns),
            "frame_id": "base_yaw",
            "linear": {"x": float(twist[0]), "y": float(twist[1])},
            "yaw_rate": float(twist[2]),
            "mode": mode,
            "light_visible": bool(visible),
        }
    )


def encode_run(scenario: Scenario, result: EpisodeResult, trace: Trace, plans: list[np.ndarray]) -> bytes:
    """The MCAP bytes of one episode (first message of each channel schema-checked)."""
    buf = BytesIO()
    writer = Writer(buf, chunk_size=1 << 20, compression=CompressionType.ZSTD, enable_data_crcs=True)
    writer.start(profile="", library="miracle-go1/1")
    ids: dict[str, int] = {}
    schema_ids: dict[str, int] = {}
    for topic, name in CHANNELS:
        if name not in schema_ids:
            schema_ids[name] = writer.register_schema(name, "jsonschema", schemas.schema_bytes(name))
        meta = {"frame_id": ROOM_FRAME} if name == "foxglove.PoseInFrame" else {}
        ids[topic] = writer.register_channel(topic, "json", schema_ids[name], meta)
    seq = dict.fromkeys(ids, 0)

    def add(topic: str, ns: int, payload: bytes) -> None:
        if seq[topic] == 0:
            schemas.validate(dict(CHANNELS)[topic], json.loads(payload), f"go1 {scenario.name} {topic}")
        writer.add_message(ids[topic], ns, payload, ns, seq[topic])
        seq[topic] += 1

    add("/tf", 0, encode_transform(0, WORLD_FRAME, ROOM_FRAME))
    add("/scene", 0, encode_json(scene_update(scenario)))
    add("/stimulus/pose", 0, encode_pose(0, ROOM_FRAME, scenario.light, 0.0))
    for t, waypoints in zip(trace.plan_times, plans, strict=True):
        ns = seconds_to_ns(t)
        add("/robot/plan", ns, encode_json(_plan_update(ns, waypoints)))
    last = -1
    for t, x, y, z, yaw in trace.pose:
        ns = seconds_to_ns(t)
        if ns <= last:
            continue
        last = ns
        add("/robot/pose", ns, encode_pose(ns, ROOM_FRAME, (x, y, z), yaw))
    for (t, vx, vy, wz, mode), (_, visible, _, _) in zip(trace.commands, trace.readings, strict=True):
        add("/robot/command", seconds_to_ns(t), _command(seconds_to_ns(t), (vx, vy, wz), mode, visible))
    writer.add_metadata(
        "go1_episode",
        {
            "scenario": json.dumps(scenario.to_dict(), sort_keys=True),
            "result": json.dumps(result_record(result), sort_keys=True),
        },
    )
    writer.finish()
    return buf.getvalue()


def result_record(result: EpisodeResult) -> dict[str, Any]:
    """The result without its wall-clock fields (so the file's bytes do not depend on machine speed)."""
    record = asdict(result)
    record.pop("wall_time_s")
    record.pop("real_time_factor")
    return record


def write_run(
    path: Path, scenario: Scenario, result: EpisodeResult, trace: Trace, plans: list[np.ndarray]
) -> None:
    """Atomically write one episode's MCAP to ``path``."""
    atomic_write_bytes(path, encode_run(scenario, result, trace, plans))
