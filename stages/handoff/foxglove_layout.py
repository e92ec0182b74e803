"""Foxglove layouts: ``foxglove/layout-mcap.json`` for MCAP episodes, ``layout-rosbag2.json`` for the bags.

Left, a 3D panel in frame ``room``: the room (``/scene``: walls, goals, start), the participant's pose and the
reconstructed stimulus (``/stimulus/pose``), each with its path so far, drawn by two user scripts that turn
the pose streams into ``foxglove.PosesInFrame`` lines (``/miracle/participant_path``,
``/miracle/stimulus_path``; a seek backwards restarts them). Right, the episode metadata (``/episode``:
``miracle.Episode`` in the MCAP form, ``miracle_msgs/msg/Episode`` with the tier in the rosbag2 form) above
the current raw DeFINE row (``/participant/raw``). The two forms differ in the pose messages the scripts
read: ``foxglove.PoseInFrame`` (``timestamp``, ``frame_id``, ``pose``) in the MCAP episodes,
``geometry_msgs/msg/PoseStamped`` (``header.stamp``, ``header.frame_id``, ``pose``) in the bags. Import a
layout in Foxglove with Layouts > Import from file.
"""

from __future__ import annotations

from typing import Any

__all__ = ["FORMS", "LAYOUT_FILES", "PATH_SCRIPTS", "layout"]

#: episode form -> the layout file in the bundle
LAYOUT_FILES = {"mcap": "foxglove/layout-mcap.json", "rosbag2": "foxglove/layout-rosbag2.json"}
FORMS = tuple(LAYOUT_FILES)

#: script output topic -> input pose topic
PATH_SCRIPTS = {"/miracle/participant_path": "/participant/pose", "/miracle/stimulus_path": "/stimulus/pose"}

_SCRIPT = """// MIRACLE: draws the path of {source} so far as a line (miracle handoff, {form} form).
import {{ Input, Message }} from "./types";

export const inputs = ["{source}"];
export const output = "{output}";

type Pose = Message<"foxglove.PosesInFrame">["poses"][number];
let poses: Pose[] = [];
let last = -1;

export default function script(event: Input<"{source}">): Message<"foxglove.PosesInFrame"> {{
  const message = event.message;
  const stamp = {stamp};
  const frameId = {frame};
  const t = stamp.sec + stamp.nsec * 1e-9;
  if (t < last) {{
    poses = [];
  }}
  last = t;
  poses.push(message.pose);
  return {{ timestamp: stamp, frame_id: frameId, poses }};
}}
"""
#: form -> (how a pose message's stamp and frame are read by the script)
_ACCESS = {
    "mcap": ("message.timestamp", "message.frame_id"),
    "rosbag2": ("message.header.stamp", "message.header.frame_id"),
}

PARTICIPANT_COLOUR, STIMULUS_COLOUR = "#3b82f6", "#f59e0b"


def _pose_topic(colour: str) -> dict[str, Any]:
    return {"visible": True, "type": "arrow", "color": colour, "arrowScale": [0.5, 0.12, 0.12]}


def _path_topic(colour: str) -> dict[str, Any]:
    return {"visible": True, "type": "line", "lineWidth": 0.04, "gradient": [colour, colour]}


def _three_d(room_extent_m: float) -> dict[str, Any]:
    return {
        "cameraState": {
            "perspective": True,
            "distance": round(1.6 * room_extent_m, 2),
            "phi": 35,
            "thetaOffset": 0,
            "target": [0, 0, 0],
            "targetOffset": [0, 0, 0],
            "targetOrientation": [0, 0, 0, 1],
            "fovy": 45,
            "near": 0.05,
            "far": 500,
        },
        "followMode": "follow-none",
        "followTf": "room",
        "scene": {"transforms": {"showLabel": False}, "meshUpAxis": "z_up"},
        "transforms": {},
        "topics": {
            "/scene": {"visible": True},
            "/participant/pose": _pose_topic(PARTICIPANT_COLOUR),
            "/stimulus/pose": _pose_topic(STIMULUS_COLOUR),
            "/miracle/participant_path": _path_topic(PARTICIPANT_COLOUR),
            "/miracle/stimulus_path": _path_topic(STIMULUS_COLOUR),
        },
        "layers": {
            "grid": {
                "layerId": "foxglove.Grid",
                "instanceId": "grid",
                "label": "Floor (1 m)",
                "visible": True,
                "frameId": "room",
                "size": max(2, round(room_extent_m)),
                "divisions": max(2, round(room_extent_m)),
                "lineWidth": 1,
                "color": "#9ca3af66",
                "position": [0, 0, 0],
                "rotation": [0, 0, 0],
            }
        },
        "publish": {"type": "point", "poseTopic": "", "pointTopic": "", "poseEstimateTopic": ""},
        "imageMode": {},
        "foxglovePanelTitle": "Room, path and stimulus",
    }


def layout(room_extent_m: float, form: str = "mcap") -> dict[str, Any]:
    """The layout document of one episode ``form`` (``mcap`` or ``rosbag2``); ``room_extent_m`` (the largest
    room side) sizes the floor grid and camera."""
    stamp, frame = _ACCESS[form]
    scripts = {
        f"miracle-{output.rsplit('/', 1)[1]}": {
            "name": output.rsplit("/", 1)[1],
            "sourceCode": _SCRIPT.format(source=source, output=output, form=form, stamp=stamp, frame=frame),
        }
        for output, source in PATH_SCRIPTS.items()
    }
    return {
        "configById": {
            "3D!room": _three_d(room_extent_m),
            "RawMessages!episode": {
                "topicPath": "/episode",
                "diffEnabled": False,
                "expansion": "all",
                "foxglovePanelTitle": "Episode metadata" + (" and tier" if form == "rosbag2" else ""),
            },
            "RawMessages!raw": {
                "topicPath": "/participant/raw",
                "diffEnabled": False,
                "expansion": "all",
                "foxglovePanelTitle": "Raw DeFINE row",
            },
        },
        "globalVariables": {},
        "userNodes": scripts,
        "playbackConfig": {"speed": 1},
        "layout": {
            "direction": "row",
            "first": "3D!room",
            "second": {
                "direction": "column",
                "first": "RawMessages!episode",
                "second": "RawMessages!raw",
                "splitPercentage": 60,
            },
            "splitPercentage": 66,
        },
    }
