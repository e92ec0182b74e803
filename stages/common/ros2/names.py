"""The robot's ROS 2 topic and frame names (one place: the node, the simulated robot and the recorder).

| topic | type | direction (from the policy node) |
| --- | --- | --- |
| ``/odom`` | ``nav_msgs/msg/Odometry`` (frame ``odom`` = the room frame, child ``base_link``) | in |
| ``/miracle/light`` | ``geometry_msgs/msg/PointStamped`` in ``base_link``: the light now (NaN: none) | in |
| ``/map`` | ``nav_msgs/msg/OccupancyGrid`` (optional, latched) | in |
| ``/miracle/stop`` | ``std_msgs/msg/Bool``: ``true`` holds the robot (e-stop), ``false`` releases | in |
| ``/scan`` | ``sensor_msgs/msg/LaserScan`` in ``head`` (360 degrees from angle 0; optional) | in |
| ``/tf`` | ``odom`` -> ``head``: where the scan was taken (with ``/scan``) | in |
| ``/clock`` | ``rosgraph_msgs/msg/Clock`` (simulation only) | in |
| ``/cmd_vel`` | ``geometry_msgs/msg/Twist`` (``linear.x``, ``linear.y``, ``angular.z``; base_link) | out |
| ``/miracle/plan`` | ``nav_msgs/msg/Path`` (frame ``odom``): the policy's latest plan | out |
| ``/miracle/state`` | ``std_msgs/msg/String``: JSON, one per command (docs/DEPLOY.md) | out |
| ``/tf`` (recorded) | ``tf2_msgs/msg/TFMessage``: ``odom`` -> ``base_link`` and ``odom`` -> ``head`` | - |
"""

from __future__ import annotations

__all__ = [
    "BASE_FRAME",
    "CLOCK",
    "CMD_VEL",
    "HEAD_FRAME",
    "LIGHT",
    "MAP",
    "MAX_DOMAIN_ID",
    "ODOM",
    "ODOM_FRAME",
    "PLAN",
    "SCAN",
    "STATE",
    "STOP",
    "TF",
]

MAX_DOMAIN_ID = 232  # the highest DDS domain id the default RTPS port mapping allows
ODOM = "/odom"
LIGHT = "/miracle/light"
MAP = "/map"
STOP = "/miracle/stop"
CLOCK = "/clock"
CMD_VEL = "/cmd_vel"
PLAN = "/miracle/plan"
STATE = "/miracle/state"
TF = "/tf"

SCAN = "/scan"
ODOM_FRAME = "odom"
HEAD_FRAME = "head"
BASE_FRAME = "base_link"
