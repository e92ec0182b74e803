"""The ROS 2 structs' CDR against rosbags' ROS 2 typestore: same bytes both ways, same values back."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from stages.common.ros2 import msgs as m

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)


def _header(frame: str, sec: int = 12, nsec: int = 345_000_000) -> m.Header:
    return m.Header(m.Time(sec, nsec), frame)


def _samples() -> list[object]:
    odom = m.Odometry(_header("odom"), "base_link")
    odom.pose.pose = m.Pose(m.Point(1.25, -2.5, 0.28), m.Quaternion(0.0, 0.0, math.sin(0.3), math.cos(0.3)))
    odom.pose.covariance = [float(i) for i in range(36)]
    odom.twist.twist = m.Twist(m.Vector3(0.4, -0.1, 0.0), m.Vector3(0.0, 0.0, 0.7))
    tf = m.TransformStamped(_header("odom"), "base_link", m.Transform(m.Vector3(1, 2, 0.3), m.Quaternion()))
    grid = m.OccupancyGrid(
        _header("map"), m.MapMetaData(m.Time(1, 2), 0.125, 3, 2, m.Pose()), [0, 100, -1, 0, 0, 50]
    )
    return [
        m.Twist(m.Vector3(0.5, -0.25, 0.0), m.Vector3(0.0, 0.0, -1.2)),
        odom,
        m.PointStamped(_header("base_link"), m.Point(2.0, -0.5, 0.6)),
        m.PointStamped(_header("base_link"), m.Point(math.nan, math.nan, math.nan)),
        m.Path(
            _header("odom"),
            [m.PoseStamped(_header("odom"), m.Pose(m.Point(x, -x, 0.0))) for x in (0.0, 0.5, 1.0)],
        ),
        m.Path(_header("odom"), []),
        m.Bool(True),
        m.String('{"mode": "search", "stop": null}'),
        m.Clock(m.Time(60, 999_999_999)),
        m.LaserScan(_header("head"), 0.0, 6.25, 0.0625, 0.0, 0.125, 0.0, 8.0, [1.5, math.inf, 0.25], []),
        m.TFMessage([tf, tf]),
        grid,
    ]


def _plain(value: object) -> object:
    """rosbags' message or ours as nested plain values (NaN-safe)."""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else value
    if isinstance(value, np.ndarray | list | tuple):
        return [_plain(v) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    if hasattr(value, "__dataclass_fields__"):
        return {k: _plain(getattr(value, k)) for k in value.__dataclass_fields__ if not k.startswith("__")}
    return value


@pytest.mark.parametrize("msg", _samples(), ids=lambda s: type(s).__name__)
def test_cdr_matches_rosbags(msg: object) -> None:
    name = m.ROS_NAME[type(msg)]
    ours = msg.serialize()  # type: ignore[attr-defined]
    assert ours[:4] == b"\x00\x01\x00\x00"  # CDR little endian, as ROS 2
    theirs = TYPESTORE.deserialize_cdr(ours, name)
    assert _plain(theirs) == _plain(msg)
    back = bytes(TYPESTORE.serialize_cdr(theirs, name))
    assert back == ours
    assert _plain(type(msg).deserialize(back)) == _plain(msg)  # type: ignore[attr-defined]


def test_dds_type_names_follow_ros2() -> None:
    assert m.Twist.__idl_typename__ == "geometry_msgs::msg::dds_::Twist_"
    assert m.ROS_NAME[m.Odometry] == "nav_msgs/msg/Odometry"
    for cls, name in m.ROS_NAME.items():
        assert name in TYPESTORE.types, f"{cls.__name__}: {name} is not a ROS 2 type"
