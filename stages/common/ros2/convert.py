"""Between the robot's plain values and ROS 2 messages: stamps, planar poses, twists, detections, plans."""

from __future__ import annotations

import math
from collections.abc import Sequence

from stages.common.ros2 import msgs as m
from stages.common.ros2.names import BASE_FRAME, ODOM_FRAME

__all__ = [
    "odometry",
    "path",
    "planar_pose",
    "stamp",
    "stamp_ns",
    "to_seconds",
    "transform",
    "twist",
    "twist_tuple",
]

_NS = 1_000_000_000


def stamp(ns: int) -> m.Time:
    """``builtin_interfaces/Time`` of ``ns`` nanoseconds."""
    return m.Time(ns // _NS, ns % _NS)


def stamp_ns(time: m.Time) -> int:
    return int(time.sec) * _NS + int(time.nanosec)


def to_seconds(time: m.Time) -> float:
    return stamp_ns(time) / _NS


def odometry(
    ns: int,
    x: float,
    y: float,
    z: float,
    *,
    quat_wxyz: Sequence[float],
    velocity: Sequence[float] = (0.0,) * 6,
) -> m.Odometry:
    """``nav_msgs/Odometry`` in ``odom`` of the base at ``(x, y, z)`` with orientation ``quat_wxyz`` and
    ``velocity`` (vx, vy, vz in the odom frame, then wx, wy, wz) reported in ``base_link`` as ROS does."""
    w, qx, qy, qz = (float(v) for v in quat_wxyz)
    yaw = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy, vz, wx, wy, wz = (float(v) for v in velocity)
    msg = m.Odometry(m.Header(stamp(ns), ODOM_FRAME), BASE_FRAME)
    msg.pose.pose = m.Pose(m.Point(x, y, z), m.Quaternion(qx, qy, qz, w))
    msg.twist.twist = m.Twist(m.Vector3(c * vx + s * vy, -s * vx + c * vy, vz), m.Vector3(wx, wy, wz))
    return msg


def planar_pose(msg: m.Odometry) -> tuple[float, float, float]:
    """``(x, y, yaw)`` of an odometry message (yaw by the same formula as the simulation's)."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return float(p.x), float(p.y), yaw


def transform(msg: m.Odometry) -> m.TFMessage:
    """``/tf``: ``odom`` -> ``base_link`` from an odometry message."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    tf = m.TransformStamped(
        m.Header(msg.header.stamp, msg.header.frame_id),
        msg.child_frame_id,
        m.Transform(m.Vector3(p.x, p.y, p.z), m.Quaternion(q.x, q.y, q.z, q.w)),
    )
    return m.TFMessage([tf])


def twist(vx: float, vy: float, wz: float) -> m.Twist:
    return m.Twist(m.Vector3(vx, vy, 0.0), m.Vector3(0.0, 0.0, wz))


def twist_tuple(msg: m.Twist) -> tuple[float, float, float]:
    return float(msg.linear.x), float(msg.linear.y), float(msg.angular.z)


def path(ns: int, points: Sequence[Sequence[float]], frame: str = ODOM_FRAME) -> m.Path:
    """``nav_msgs/Path`` through planar ``points`` (x, y), orientations left at identity."""
    header = m.Header(stamp(ns), frame)
    poses = [m.PoseStamped(header, m.Pose(m.Point(float(p[0]), float(p[1]), 0.0))) for p in points]
    return m.Path(header, poses)
