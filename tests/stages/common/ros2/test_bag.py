"""The ROS 2 bag recorder: a rosbag2 folder (MCAP, ros2msg schemas, CDR) that rosbags and mcap read."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from stages.common.ros2 import convert as cv
from stages.common.ros2 import msgs as m
from stages.common.ros2.bag import BagRecorder

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def test_bag_holds_what_was_written(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    with BagRecorder(bag) as rec:
        for i in range(5):
            ns = i * 100_000_000
            rec.write("/cmd_vel", cv.twist(0.1 * i, -0.05, 0.2), 1_700_000_000_000_000_000 + ns)
            rec.write("/odom", cv.odometry(ns, 1.0, 2.0, 0.28, quat_wxyz=(1.0, 0.0, 0.0, 0.0)))
            rec.write("/clock", m.Clock(cv.stamp(ns)))
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "run.mcap"]
    assert not list(tmp_path.glob(".run.tmp-*"))
    with Reader(bag) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == {
            "/cmd_vel": "geometry_msgs/msg/Twist",
            "/odom": "nav_msgs/msg/Odometry",
            "/clock": "rosgraph_msgs/msg/Clock",
        }
        cmd = [c for c in reader.connections if c.topic == "/cmd_vel"]
        got = [
            (t, TYPESTORE.deserialize_cdr(raw, "geometry_msgs/msg/Twist"))
            for _, t, raw in reader.messages(cmd)
        ]
    assert [round(tw.linear.x, 9) for _, tw in got] == [0.0, 0.1, 0.2, 0.3, 0.4]
    assert [t for t, _ in got] == [1_700_000_000_000_000_000 + i * 100_000_000 for i in range(5)]
    with (bag / "run.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    assert {s.name: s.encoding for s in summary.schemas.values()}["geometry_msgs/msg/Twist"] == "ros2msg"
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}


def test_a_failed_run_leaves_no_bag(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    with pytest.raises(RuntimeError), BagRecorder(bag) as rec:
        rec.write("/cmd_vel", cv.twist(0.1, 0.0, 0.0))
        raise RuntimeError("the episode failed")
    assert not bag.exists()
    assert list(tmp_path.iterdir()) == []


def test_a_rerun_replaces_the_bag(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    for vx in (0.1, 0.2):
        with BagRecorder(bag) as rec:
            rec.write("/cmd_vel", cv.twist(vx, 0.0, 0.0))
    with Reader(bag) as reader:
        (raw,) = [raw for _, _, raw in reader.messages()]
    assert TYPESTORE.deserialize_cdr(raw, "geometry_msgs/msg/Twist").linear.x == 0.2
