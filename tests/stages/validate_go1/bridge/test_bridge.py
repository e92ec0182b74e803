"""``validate-go1 --bridge dds``: the simulated Go1 and the policy node in two processes over loopback DDS
give the in-process outcome on the same rooms, and the robot runs are ROS 2 bags rosbags and mcap read."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from stages.validate_go1 import Go1Config, run
from stages.validate_go1.suite import default_suite

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _rooms(tmp_path: Path) -> Path:
    scenarios = [s.to_dict() for s in default_suite(0, 0, 2)]  # two hidden-goal rooms
    path = tmp_path / "rooms.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": scenarios}))
    return path


def _commands(mcap_file: Path) -> list[tuple[float, float, float]]:
    """The commands the gait followed, from a validation episode's Foxglove MCAP."""
    with mcap_file.open("rb") as f:
        return [
            (d["linear"]["x"], d["linear"]["y"], d["yaw_rate"])
            for d in (
                json.loads(msg.data) for _, _, msg in make_reader(f).iter_messages(topics=["/robot/command"])
            )
        ]


@pytest.mark.slow
def test_bridge_gives_the_in_process_outcome_and_ros2_bags(small_policy: Path, tmp_path: Path) -> None:
    rooms = _rooms(tmp_path)
    settings = {"model": "builtin", "baselines": (), "timeout_s": 5.0, "progress": False}
    local = run(Go1Config(small_policy, tmp_path / "local", scenarios=rooms, **settings))
    dds = run(
        Go1Config(small_policy, tmp_path / "dds", scenarios=rooms, bridge="dds", dds_domain=77, **settings)
    )
    assert local.ran == dds.ran == 2
    for name in ("h00", "h01"):
        here = json.loads((tmp_path / "local" / "scenarios" / f"{name}.json").read_text())["results"]
        there = json.loads((tmp_path / "dds" / "scenarios" / f"{name}.json").read_text())["results"]
        assert set(here) == set(there) == {"policy"}
        for controller, result in here.items():
            other = there[controller]
            assert other["outcome"] == result["outcome"], (name, controller)
            for key in ("path_length_m", "final_distance_m", "sim_time_s", "plans"):  # lock-step: no jitter
                assert other[key] == pytest.approx(result[key], abs=1e-3), (name, key)
    bag = tmp_path / "dds" / "bags" / "h00__policy"
    with Reader(bag) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert topics["/cmd_vel"] == "geometry_msgs/msg/Twist"
        for topic in ("/odom", "/tf", "/clock", "/miracle/light", "/miracle/plan", "/scan"):
            assert topic in topics, topic
        cmd = [c for c in reader.connections if c.topic == "/cmd_vel"]
        twists = [
            TYPESTORE.deserialize_cdr(raw, "geometry_msgs/msg/Twist") for _, _, raw in reader.messages(cmd)
        ]
    got = [(t.linear.x, t.linear.y, t.angular.z) for t in twists]
    assert got == _commands(tmp_path / "dds" / "episodes" / "h00__policy.mcap")  # what the gait followed
    assert (
        got[: len(_commands(tmp_path / "local" / "episodes" / "h00__policy.mcap"))][:50]
        == (_commands(tmp_path / "local" / "episodes" / "h00__policy.mcap")[:50])
    )
    with next(bag.glob("*.mcap")).open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
