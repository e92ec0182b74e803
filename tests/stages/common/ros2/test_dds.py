"""DDS settings: ROS 2 topic names, QoS matching as ROS 2's, and the loopback config keeps traffic local."""

from __future__ import annotations

import random
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from stages.common.ros2 import msgs as m
from stages.common.ros2.dds import Bus, DdsError, DdsSettings, dds_topic, matched, wait_matched

ROOT = Path(__file__).resolve().parents[4]


def test_ros2_topic_names() -> None:
    assert dds_topic("/cmd_vel") == "rt/cmd_vel"
    assert dds_topic("/go1/miracle/state") == "rt/go1/miracle/state"
    for bad in ("cmd_vel", "/cmd_vel/", "/a//b"):
        with pytest.raises(DdsError):
            dds_topic(bad)
    with pytest.raises(DdsError, match="0-232"):
        DdsSettings(233)
    with pytest.raises(DdsError, match="no such CycloneDDS XML"):
        DdsSettings(0, "/nonexistent.xml").config_xml()


def test_qos_matches_as_in_ros2() -> None:
    bus = Bus(DdsSettings(random.randint(100, 200), "loopback"))
    reliable_out = bus.writer("/a", m.Twist, "reliable")
    sensor_in = bus.inbox("/a", m.Twist, "sensor")  # best effort reads a reliable writer
    sensor_out = bus.writer("/b", m.Twist, "sensor")
    reliable_in = bus.inbox("/b", m.Twist, "reliable")  # a reliable reader never matches best effort
    assert wait_matched([reliable_out, sensor_in.reader], 5.0)
    assert matched(sensor_out) == 0 and matched(reliable_in.reader) == 0
    reliable_out.write(m.Twist(m.Vector3(0.25)))
    assert sensor_in.wait(2.0)
    assert [t.linear.x for t in sensor_in.take()] == [0.25]


def test_loopback_config_uses_only_127_0_0_1(tmp_path: Path) -> None:
    log = tmp_path / "cyclonedds.log"
    script = textwrap.dedent(
        f"""
        from cyclonedds.domain import Domain, DomainParticipant
        from stages.common.ros2.dds import DdsSettings
        xml = DdsSettings(0, "loopback").config_xml()
        trace = "<Tracing><Category>config,discovery</Category><OutputFile>{log}</OutputFile></Tracing>"
        domain = Domain(201, xml.replace("</General>", "</General>" + trace))
        participant = DomainParticipant(201)
        """
    )
    subprocess.run([sys.executable, "-c", script], cwd=ROOT, check=True, timeout=60)
    text = log.read_text()
    selected = [line for line in text.splitlines() if "selected interfaces:" in line]
    assert selected and all("selected interfaces: lo " in line for line in selected), selected
    assert "ownip: udp/127.0.0.1" in text
    peers = [line for line in text.splitlines() if "add_peer_address: add" in line]
    assert peers and all("udp/127.0.0.1:" in line for line in peers)
    assert "AllowMulticast/#text: false" in text
