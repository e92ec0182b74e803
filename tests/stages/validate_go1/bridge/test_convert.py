"""The bridge's conversions: detections, scans, maps, the profile's clamp and the pose's yaw."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stages.common.ros2 import convert as cv
from stages.common.ros2 import msgs as m
from stages.common.ros2 import names
from stages.validate_go1.bridge.grid import room_from_grid
from stages.validate_go1.bridge.node import range_scan, reading_from
from stages.validate_go1.bridge.profile import PROFILES
from stages.validate_go1.bridge.remote import laser_scan
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.mapping import RangeScan


def test_detection_in_base_link_becomes_the_room_estimate() -> None:
    x, y, yaw = 1.0, -2.0, 0.7
    light = (3.0, 0.5)
    dx, dy = light[0] - x, light[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    det = m.PointStamped(m.Header(frame_id=names.BASE_FRAME), m.Point(c * dx + s * dy, -s * dx + c * dy, 0.0))
    r = reading_from(det, x, y, yaw)
    assert r.visible and r.estimate == pytest.approx(light, abs=1e-12)
    assert r.range == pytest.approx(math.hypot(dx, dy))
    in_room = reading_from(m.PointStamped(m.Header(frame_id="odom"), m.Point(*light, 0.0)), x, y, yaw)
    assert in_room.estimate == light and in_room.bearing == pytest.approx(r.bearing)
    assert not reading_from(m.PointStamped(point=m.Point(math.nan, math.nan, math.nan)), x, y, yaw).visible
    assert not reading_from(None, x, y, yaw).visible


def test_odometry_gives_back_the_simulations_yaw() -> None:
    w, qx, qy, qz = 0.9, 0.05, -0.03, 0.43
    n = math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
    q = (w / n, qx / n, qy / n, qz / n)
    yaw = math.atan2(
        2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] ** 2 + q[3] ** 2)
    )  # episode.measure's
    msg = m.Odometry.deserialize(cv.odometry(123, 1.5, -0.25, 0.3, quat_wxyz=q).serialize())
    assert cv.planar_pose(msg) == (1.5, -0.25, yaw)  # bit for bit through CDR
    assert cv.stamp_ns(msg.header.stamp) == 123


def test_scan_round_trip_keeps_angles_exact() -> None:
    n, yaw = 90, 0.4
    angles = yaw + np.arange(n) * (2 * math.pi / n)
    ranges = np.linspace(0.5, 7.5, n)
    ranges[3] = np.inf
    scan = RangeScan((0.2, -0.1), angles, ranges, 8.0)
    msg, tf = laser_scan(5, scan, yaw)
    back = range_scan(m.LaserScan.deserialize(msg.serialize()), tf.transforms[0], yaw)
    assert back.origin == scan.origin and back.max_range == 8.0
    np.testing.assert_allclose(back.angles, angles, rtol=0, atol=1e-7)
    np.testing.assert_allclose(back.ranges, ranges, rtol=1e-7)  # float32 on the wire
    assert np.isinf(back.ranges[3])


def test_grid_becomes_room_and_boxes() -> None:
    res, w, h = 0.5, 8, 6  # a 4 x 3 m room
    data = [0] * (w * h)
    for col in (2, 3, 4):
        data[2 * w + col] = 100  # one run of three cells in row 2
    data[5 * w + 7] = 60
    info = m.MapMetaData(resolution=res, width=w, height=h, origin=m.Pose(m.Point(-2.0, -1.5, 0.0)))
    size, boxes = room_from_grid(m.OccupancyGrid(info=info, data=data))
    assert size == (4.0, 3.0)
    assert boxes == ((-0.25, -0.25, 0.75, 0.25), (1.75, 1.25, 0.25, 0.25))
    off = m.MapMetaData(resolution=res, width=w, height=h, origin=m.Pose(m.Point(0.0, 0.0, 0.0)))
    with pytest.raises(ScenarioError, match="not the odom origin"):
        room_from_grid(m.OccupancyGrid(info=off, data=data))


def test_profiles_clamp_and_never_send_nan() -> None:
    go1 = PROFILES["go1"]
    assert go1.clamp(2.0, -1.0, -3.0) == (1.5, -0.8, -1.2)
    assert go1.clamp(math.nan, math.inf, 0.5) == (0.0, 0.0, 0.5)
    assert PROFILES["go1-sim"].clamp(0.7, 0.1, 1.1) == (0.6, 0.1, 1.0)
