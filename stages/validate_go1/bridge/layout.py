"""The Foxglove layout that opens a robot run's ROS 2 bag (``REPORT/bags/<scenario>__<controller>/``).

Left, a 3D panel in ``odom`` following ``base_link``: the trunk's odometry (an arrow), the policy's plan
(``/miracle/plan``, a line), the range scan (``/scan``) and the frames of ``/tf``. Right, above: the commands
the robot followed (``/cmd_vel``: forward, sideways, yaw rate) and the measured speeds (``/odom`` twist)
over time; below: the node's state (``/miracle/state``: mode, why a command was held, input ages). Written
once as ``REPORT/bags/foxglove_layout.json``; import it in Foxglove with Layouts > Import from file, then
open the bag's ``.mcap``.
"""

from __future__ import annotations

from typing import Any

from stages.common.ros2 import names

__all__ = ["LAYOUT_FILE", "robot_run_layout"]

LAYOUT_FILE = "foxglove_layout.json"


def _series(path: str, label: str) -> dict[str, Any]:
    return {"value": path, "enabled": True, "timestampMethod": "receiveTime", "label": label}


def robot_run_layout() -> dict[str, Any]:
    """The layout document (module doc)."""
    three_d = {
        "cameraState": {"distance": 12, "perspective": True, "phi": 40, "thetaOffset": 0, "fovy": 45},
        "followMode": "follow-position",
        "followTf": names.BASE_FRAME,
        "scene": {"meshUpAxis": "z_up"},
        "topics": {
            names.ODOM: {"visible": True, "type": "arrow"},
            names.PLAN: {
                "visible": True,
                "type": "line",
                "lineWidth": 0.04,
                "gradient": ["#22c55e", "#22c55e"],
            },
            names.SCAN: {"visible": True, "pointSize": 4, "colorField": "range"},
        },
        "layers": {
            "grid": {"layerId": "foxglove.Grid", "frameId": names.ODOM_FRAME, "size": 12, "divisions": 12}
        },
        "foxglovePanelTitle": "Robot, plan and scan (odom)",
    }
    plot = {
        "paths": [
            _series(f"{names.CMD_VEL}.linear.x", "cmd vx"),
            _series(f"{names.CMD_VEL}.linear.y", "cmd vy"),
            _series(f"{names.CMD_VEL}.angular.z", "cmd yaw rate"),
            _series(f"{names.ODOM}.twist.twist.linear.x", "odom vx"),
            _series(f"{names.ODOM}.twist.twist.angular.z", "odom yaw rate"),
        ],
        "showLegend": True,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "foxglovePanelTitle": "/cmd_vel and odometry",
    }
    state = {
        "topicPath": f"{names.STATE}.data",
        "diffEnabled": False,
        "foxglovePanelTitle": "Node state (JSON)",
    }
    return {
        "configById": {"3D!robot": three_d, "Plot!cmd": plot, "RawMessages!state": state},
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {
            "direction": "row",
            "first": "3D!robot",
            "second": {
                "direction": "column",
                "first": "Plot!cmd",
                "second": "RawMessages!state",
                "splitPercentage": 60,
            },
            "splitPercentage": 60,
        },
    }
