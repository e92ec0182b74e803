"""Pure conversions from the dataset's JSON messages (Foxglove schemas, miracle.RawRow) to ROS 2 messages.

Each function takes the decoded JSON record of one MCAP message and returns a rosbags message object of
the Jazzy typestore (:func:`stages.handoff.rosmsgs.typestore`). Times stay relative to the episode start:
``{sec, nsec}`` becomes ``builtin_interfaces/Time(sec, nanosec)``.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from stages.handoff.errors import BundleError
from stages.handoff.rosmsgs import typestore

__all__ = [
    "PARTICIPANT_FRAME",
    "clock_msg",
    "episode_msg",
    "marker_array",
    "participant_tf",
    "path_msg",
    "pose_stamped",
    "raw_row",
    "tf_message",
]

#: The TF frame of the participant (child of the pose's frame, ``room``).
PARTICIPANT_FRAME = "participant"

_T = typestore().types
# Foxglove LinePrimitive type -> (Marker type, close the loop)
_MARKER = _T["visualization_msgs/msg/Marker"]
ADD, ARROW, CUBE, SPHERE, CYLINDER, LINE_STRIP, LINE_LIST, TEXT = (
    int(getattr(_MARKER, name))
    for name in ("ADD", "ARROW", "CUBE", "SPHERE", "CYLINDER", "LINE_STRIP", "LINE_LIST", "TEXT_VIEW_FACING")
)
_LINE_TYPES = {0: (LINE_STRIP, False), 1: (LINE_STRIP, True), 2: (LINE_LIST, False)}
_ZERO = {"sec": 0, "nsec": 0}


def _time(stamp: dict[str, int]) -> Any:
    return _T["builtin_interfaces/msg/Time"](sec=int(stamp["sec"]), nanosec=int(stamp["nsec"]))


def _header(stamp: dict[str, int], frame_id: str) -> Any:
    return _T["std_msgs/msg/Header"](stamp=_time(stamp), frame_id=frame_id)


def _vec(v: dict[str, float], kind: str = "geometry_msgs/msg/Vector3") -> Any:
    return _T[kind](x=float(v["x"]), y=float(v["y"]), z=float(v["z"]))


def _quat(q: dict[str, float]) -> Any:
    return _T["geometry_msgs/msg/Quaternion"](
        x=float(q["x"]), y=float(q["y"]), z=float(q["z"]), w=float(q["w"])
    )


def _pose(pose: dict[str, Any]) -> Any:
    return _T["geometry_msgs/msg/Pose"](
        position=_vec(pose["position"], "geometry_msgs/msg/Point"), orientation=_quat(pose["orientation"])
    )


def _color(c: dict[str, float]) -> Any:
    return _T["std_msgs/msg/ColorRGBA"](r=float(c["r"]), g=float(c["g"]), b=float(c["b"]), a=float(c["a"]))


def pose_stamped(msg: dict[str, Any]) -> Any:
    """``foxglove.PoseInFrame`` -> ``geometry_msgs/msg/PoseStamped`` (same frame, stamp and pose)."""
    return _T["geometry_msgs/msg/PoseStamped"](
        header=_header(msg["timestamp"], msg["frame_id"]), pose=_pose(msg["pose"])
    )


def tf_message(msg: dict[str, Any]) -> Any:
    """``foxglove.FrameTransform`` -> ``tf2_msgs/msg/TFMessage`` holding one ``TransformStamped``."""
    transform = _T["geometry_msgs/msg/Transform"](
        translation=_vec(msg["translation"]), rotation=_quat(msg["rotation"])
    )
    stamped = _T["geometry_msgs/msg/TransformStamped"](
        header=_header(msg["timestamp"], msg["parent_frame_id"]),
        child_frame_id=msg["child_frame_id"],
        transform=transform,
    )
    return _T["tf2_msgs/msg/TFMessage"](transforms=[stamped])


def participant_tf(msg: dict[str, Any]) -> Any:
    """``foxglove.PoseInFrame`` of the participant -> ``tf2_msgs/msg/TFMessage``: the transform from the
    pose's frame (``room``) to :data:`PARTICIPANT_FRAME` at the pose's stamp."""
    pose = msg["pose"]
    transform = _T["geometry_msgs/msg/Transform"](
        translation=_vec(pose["position"]), rotation=_quat(pose["orientation"])
    )
    stamped = _T["geometry_msgs/msg/TransformStamped"](
        header=_header(msg["timestamp"], msg["frame_id"]),
        child_frame_id=PARTICIPANT_FRAME,
        transform=transform,
    )
    return _T["tf2_msgs/msg/TFMessage"](transforms=[stamped])


def clock_msg(log_time_ns: int) -> Any:
    """``rosgraph_msgs/msg/Clock`` at ``log_time_ns`` (time since the episode start, as every stamp)."""
    sec, nsec = divmod(int(log_time_ns), 1_000_000_000)
    return _T["rosgraph_msgs/msg/Clock"](clock=_time({"sec": sec, "nsec": nsec}))


def raw_row(msg: dict[str, Any]) -> Any:
    """``miracle.RawRow`` -> ``miracle_msgs/msg/RawRow`` (columns in the record's order)."""
    fields: dict[str, str] = msg["fields"]
    return _T["miracle_msgs/msg/RawRow"](
        header=_header(msg["timestamp"], "room"),
        row_index=int(msg["row_index"]),
        columns=list(fields),
        values=[str(v) for v in fields.values()],
        repaired=list(msg["repaired"]),
    )


def _marker(
    entity: dict[str, Any], number: int, kind: int, prim: dict[str, Any], scale: dict[str, float]
) -> Any:
    """One ``visualization_msgs/Marker`` (namespace = entity id) for one primitive of a Foxglove entity."""
    lifetime = entity.get("lifetime", {"sec": 0, "nsec": 0})
    empty = np.zeros(0, dtype=np.uint8)
    return _MARKER(
        header=_header(entity["timestamp"], entity["frame_id"]),
        ns=entity["id"],
        id=number,
        type=kind,
        action=ADD,
        pose=_pose(prim["pose"]),
        scale=_vec(scale),
        color=_color(prim["color"]),
        lifetime=_T["builtin_interfaces/msg/Duration"](
            sec=int(lifetime["sec"]), nanosec=int(lifetime["nsec"])
        ),
        frame_locked=bool(entity.get("frame_locked", False)),
        points=[_vec(p, "geometry_msgs/msg/Point") for p in prim.get("points", [])],
        colors=[],
        texture_resource="",
        texture=_T["sensor_msgs/msg/CompressedImage"](header=_header(_ZERO, ""), format="", data=empty),
        uv_coordinates=[],
        text=prim.get("text", ""),
        mesh_resource="",
        mesh_file=_T["visualization_msgs/msg/MeshFile"](filename="", data=empty),
        mesh_use_embedded_materials=False,
    )


def _primitives(entity: dict[str, Any]) -> list[tuple[int, dict[str, Any], dict[str, float]]]:
    """``(marker type, primitive, scale)`` for every primitive of ``entity`` that has a Marker twin."""
    out: list[tuple[int, dict[str, Any], dict[str, float]]] = []
    out += [(CUBE, p, p["size"]) for p in entity.get("cubes", [])]
    out += [(SPHERE, p, p["size"]) for p in entity.get("spheres", [])]
    out += [(CYLINDER, p, p["size"]) for p in entity.get("cylinders", [])]
    for p in entity.get("arrows", []):
        length = float(p["shaft_length"]) + float(p["head_length"])
        out.append((ARROW, p, {"x": length, "y": float(p["shaft_diameter"]), "z": float(p["head_diameter"])}))
    for p in entity.get("texts", []):
        size = float(p["font_size"])
        out.append((TEXT, p, {"x": size, "y": size, "z": size}))
    for p in entity.get("lines", []):
        kind, close = _LINE_TYPES[int(p["type"])]
        points = list(p["points"]) + (p["points"][:1] if close else [])
        width = float(p["thickness"])
        out.append((kind, {**p, "points": points}, {"x": width, "y": 0.0, "z": 0.0}))
    return out


def marker_array(msg: dict[str, Any], where: str) -> Any:
    """``foxglove.SceneUpdate`` -> ``visualization_msgs/msg/MarkerArray``, one Marker per primitive.

    Cones (cylinders with ``bottom_scale != top_scale``), triangles, models and deletions have no faithful
    Marker twin and raise :class:`BundleError` naming ``where`` rather than being dropped.
    """
    if msg.get("deletions"):
        msg_ = f"{where}: SceneUpdate deletions have no rosbag2 twin here; bundle without --format rosbag2"
        raise BundleError(msg_)
    markers = []
    for entity in msg.get("entities", []):
        for key in ("triangles", "models"):
            if entity.get(key):
                msg_ = f"{where}: entity {entity['id']!r} holds {key}, which have no Marker twin in rosbag2"
                raise BundleError(msg_)
        if any(c.get("bottom_scale", 1) != c.get("top_scale", 1) for c in entity.get("cylinders", [])):
            msg_ = (
                f"{where}: entity {entity['id']!r} holds a cone, which has no Marker twin in the rosbag2 form"
            )
            raise BundleError(msg_)
        for number, (kind, prim, scale) in enumerate(_primitives(entity)):
            markers.append(_marker(entity, number, kind, prim, scale))
    return _T["visualization_msgs/msg/MarkerArray"](markers=markers)


def path_msg(poses: list[Any]) -> Any:
    """``nav_msgs/msg/Path`` of the given ``PoseStamped`` list, stamped like the last one."""
    last = poses[-1].header if poses else _header(_ZERO, "room")
    return _T["nav_msgs/msg/Path"](header=last, poses=poses)


def episode_msg(meta: dict[str, Any], tier: int | str | None) -> Any:
    """The bag's episode record (:func:`stages.handoff.rosbag2.bag_record`) -> ``miracle_msgs/msg/Episode``
    (``tier`` as text, "" when none was assigned)."""
    return _T["miracle_msgs/msg/Episode"](
        episode_id=str(meta["episode_id"]),
        participant=str(meta["participant"]),
        session=int(meta["session"]),
        trial=int(meta["trial"]),
        block=0 if meta["block"] is None else int(meta["block"]),
        block_name=str(meta["block_name"]),
        tier="" if tier is None else str(tier),
        duration_s=float(meta["duration_s"]),
        metadata_json=json.dumps(meta, sort_keys=True, ensure_ascii=False),
    )
