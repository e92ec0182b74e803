"""The ``/scene`` message: room walls, goals and the start as a ``foxglove.SceneUpdate`` (FORMAT.md).

Frame ``room`` (x = DeFINE x, y = DeFINE z, z up). Walls are four 0.1 m cubes on the room's edges,
``room_size`` = DeFINE's ``[width, height, depth]``; goals are 0.5 m-radius discs with an ``end_N`` label,
the active one green; the start is a sphere at the settings' ``start_N`` nearest the first kept position
(within 1 m; else at that position).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["build_scene"]

WALL_THICKNESS = 0.1
GOAL_RADIUS = 0.5
_ZERO = {"sec": 0, "nsec": 0}
_IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
_WALL = {"r": 0.6, "g": 0.6, "b": 0.65, "a": 0.5}
_ACTIVE = {"r": 0.1, "g": 0.8, "b": 0.2, "a": 0.8}
_INACTIVE = {"r": 0.5, "g": 0.5, "b": 0.5, "a": 0.6}
_START = {"r": 0.2, "g": 0.4, "b": 0.9, "a": 0.9}
_TEXT = {"r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0}


def _pose(x: float, y: float, z: float) -> dict[str, Any]:
    return {"position": {"x": float(x), "y": float(y), "z": float(z)}, "orientation": dict(_IDENTITY)}


def _entity(entity_id: str, metadata: dict[str, str], **primitives: list[dict[str, Any]]) -> dict[str, Any]:
    entity: dict[str, Any] = {
        "timestamp": dict(_ZERO),
        "frame_id": "room",
        "id": entity_id,
        "lifetime": dict(_ZERO),
        "frame_locked": True,
        "metadata": [{"key": k, "value": v} for k, v in sorted(metadata.items())],
    }
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        entity[kind] = primitives.get(kind, [])
    return entity


def _walls(room_size: Sequence[float]) -> dict[str, Any]:
    width, height, depth = (float(v) for v in room_size)
    half_w, half_d, t = width / 2.0, depth / 2.0, WALL_THICKNESS
    cubes = [
        {"pose": _pose(cx, cy, height / 2.0), "size": {"x": sx, "y": sy, "z": height}, "color": dict(_WALL)}
        for cx, cy, sx, sy in (
            (half_w, 0.0, t, depth),
            (-half_w, 0.0, t, depth),
            (0.0, half_d, width, t),
            (0.0, -half_d, width, t),
        )
    ]
    return _entity("walls", {"room_size": ",".join(repr(float(v)) for v in room_size)}, cubes=cubes)


def _goals(goals: Sequence[tuple[float, float]], active: int | None) -> dict[str, Any]:
    cylinders, texts = [], []
    for i, (gx, gy) in enumerate(goals):
        color = _ACTIVE if i == active else _INACTIVE
        cylinders.append(
            {
                "pose": _pose(gx, gy, 0.01),
                "size": {"x": 2 * GOAL_RADIUS, "y": 2 * GOAL_RADIUS, "z": 0.02},
                "bottom_scale": 1.0,
                "top_scale": 1.0,
                "color": dict(color),
            }
        )
        texts.append(
            {
                "pose": _pose(gx, gy, 0.5),
                "billboard": True,
                "font_size": 14.0,
                "scale_invariant": True,
                "color": dict(_TEXT),
                "text": f"end_{i + 1}",
            }
        )
    meta = {"active_goal_index": "null" if active is None else str(active)}
    return _entity("goals", meta, cylinders=cylinders, texts=texts)


def build_scene(
    room_size: Sequence[float],
    walls_present: bool,
    goals: Sequence[tuple[float, float]],
    active: int | None,
    start_xy: tuple[float, float],
) -> dict[str, Any]:
    """The episode's ``foxglove.SceneUpdate`` (see the module docstring)."""
    entities = [_walls(room_size)] if walls_present else []
    entities.append(_goals(goals, active))
    sphere = {
        "pose": _pose(start_xy[0], start_xy[1], 0.1),
        "size": {"x": 0.2, "y": 0.2, "z": 0.2},
        "color": _START,
    }
    entities.append(_entity("start", {}, spheres=[sphere]))
    return {"deletions": [], "entities": entities}
