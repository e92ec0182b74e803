"""Each validation episode as an MCAP in the human episodes' conventions (docs/FORMAT.md), under its own
namespace: every topic starts with ``/robot/`` and every scene entity id with ``robot_``, so a robot
episode and a human one opened together in Foxglove show side by side instead of colliding.

Channels (``json`` messages, ``jsonschema`` schemas from ``schemas/json``), frame ``room``:

- ``/robot/tf`` (``foxglove.FrameTransform``, t=0): ``world`` -> ``room``, identity;
- ``/robot/scene`` (``foxglove.SceneUpdate``, t=0): ``robot_walls`` (cubes), ``robot_obstacles``,
  ``robot_goal`` (the goal circle), ``robot_start`` (an arrow);
- ``/robot/pose`` (``foxglove.PoseInFrame``, 20 Hz): the trunk, ``(x, y, z)``, orientation from yaw;
- ``/robot/body`` (``foxglove.SceneUpdate``, 10 Hz): ``robot_body``, the trunk as a box in its full
  orientation and each leg as two segments (hip-knee-foot), from the simulation's link positions;
- ``/robot/command`` (``miracle.VelocityCommand``, 10 Hz): the navigator's command, its mode, and
  whether the light was seen;
- ``/robot/plan`` (``foxglove.SceneUpdate``, per plan): ``robot_plan``, the policy's waypoints;
- ``/robot/light`` (``foxglove.PoseInFrame``, 10 Hz while lit): the light's true position.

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
    ("/robot/tf", "foxglove.FrameTransform"),
    ("/robot/scene", "foxglove.SceneUpdate"),
    ("/robot/pose", "foxglove.PoseInFrame"),
    ("/robot/body", "foxglove.SceneUpdate"),
    ("/robot/command", "miracle.VelocityCommand"),
    ("/robot/plan", "foxglove.SceneUpdate"),
    ("/robot/light", "foxglove.PoseInFrame"),
)
TRUNK_SIZE = (0.376, 0.094, 0.114)  # m, the trunk box drawn (Menagerie's collision box, 2 x half sizes)
_EMPTY = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> dict[str, Any]:
    qx, qy, qz, qw = yaw_quaternion(yaw)
    return {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}


def _line(
    kind: int, points: list[tuple[float, float, float]], color: dict[str, float], width: float
) -> dict[str, Any]:
    return {
        "type": kind,
        "pose": _pose(0.0, 0.0, 0.0),
        "thickness": width,
        "scale_invariant": False,
        "points": [{"x": float(x), "y": float(y), "z": float(z)} for x, y, z in points],
        "color": color,
        "colors": [],
        "indices": [],
    }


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
    """The ``/robot/scene`` message: walls, obstacles, goal circle and start."""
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
    start = {
        "pose": _pose(s.start[0], s.start[1], 0.05, s.start[2]),
        "shaft_length": 0.3,
        "shaft_diameter": 0.04,
        "head_length": 0.1,
        "head_diameter": 0.08,
        "color": _color(0.2, 0.4, 0.9),
    }
    entities = [
        _entity(0, "robot_walls", cubes=walls),
        _entity(0, "robot_goal", cylinders=[goal]),
        _entity(0, "robot_start", arrows=[start]),
    ]
    if obstacles:
        entities.insert(1, _entity(0, "robot_obstacles", cubes=obstacles))
    return {"deletions": [], "entities": entities}


def _plan_update(ns: int, waypoints: np.ndarray) -> dict[str, Any]:
    line = _line(0, [(float(x), float(y), 0.02) for x, y in waypoints], _color(0.9, 0.3, 0.2), 0.04)
    return {"deletions": [], "entities": [_entity(ns, "robot_plan", lines=[line])]}


def body_update(ns: int, xyz: tuple[float, float, float], links: list[float]) -> dict[str, Any]:
    """The ``/robot/body`` message: the trunk box at ``xyz`` oriented by ``links[:4]`` (w, x, y, z), and
    the legs as segments hip-knee and knee-foot from the 12 points in ``links[4:]`` (FR, FL, RR, RL)."""
    w, qx, qy, qz = links[:4]
    trunk = {
        "pose": {
            "position": dict(zip("xyz", xyz, strict=True)),
            "orientation": {"x": qx, "y": qy, "z": qz, "w": w},
        },
        "size": dict(zip("xyz", TRUNK_SIZE, strict=True)),
        "color": _color(0.25, 0.25, 0.3),
    }
    pts = [tuple(links[4 + 3 * k : 7 + 3 * k]) for k in range(12)]
    segments = [
        p for leg in range(4) for p in (pts[3 * leg], pts[3 * leg + 1], pts[3 * leg + 1], pts[3 * leg + 2])
    ]
    legs = _line(2, segments, _color(0.85, 0.5, 0.1), 0.03)  # type: ignore[arg-type]
    return {"deletions": [], "entities": [_entity(ns, "robot_body", cubes=[trunk], lines=[legs])]}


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

    add("/robot/tf", 0, encode_transform(0, WORLD_FRAME, ROOM_FRAME))
    add("/robot/scene", 0, encode_json(scene_update(scenario)))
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
    _add_body(add, trace)
    for t, lx, ly, lz, lit in trace.light:
        if lit:
            add(
                "/robot/light", seconds_to_ns(t), encode_pose(seconds_to_ns(t), ROOM_FRAME, (lx, ly, lz), 0.0)
            )
    for (t, vx, vy, wz, mode), (_, visible, _, _) in zip(trace.commands, trace.readings, strict=True):
        add("/robot/command", seconds_to_ns(t), _command(seconds_to_ns(t), (vx, vy, wz), mode, visible))
    writer.add_metadata(
        "go1_episode",
        {
            "scenario": json.dumps(scenario.to_dict(), sort_keys=True),
            "result": json.dumps(result_record(result), sort_keys=True),
        },
    )
    writer.finish()  # type: ignore[no-untyped-call]  # mcap's Writer.finish is unannotated
    return buf.getvalue()


def _add_body(add: Any, trace: Trace) -> None:
    last = -1
    for (t, x, y, z, _), (_, links) in zip(trace.pose[::2], trace.body[::2], strict=False):
        ns = seconds_to_ns(t)
        if ns > last:
            add("/robot/body", ns, encode_json(body_update(ns, (x, y, z), links)))
            last = ns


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
