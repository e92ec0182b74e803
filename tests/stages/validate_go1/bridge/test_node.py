"""The policy node over DDS on loopback: clamps, stops on stale inputs and on the e-stop, halts on SIGTERM."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from stages.common.ros2 import msgs as m
from stages.common.ros2.dds import Bus, DdsError
from stages.validate_go1.bridge.config import DriveConfig
from stages.validate_go1.bridge.node import PolicyNode, Room
from stages.validate_go1.bridge.remote import open_bridge
from stages.validate_go1.navigator import Mode
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.suite import default_suite
from tests.stages.validate_go1.bridge.helpers import LoopbackRobot, fresh_settings

ROOT = Path(__file__).resolve().parents[4]


class FixedCommand:
    """A controller that always asks for the same (too fast) command."""

    mode = Mode.FOLLOW

    def __init__(self, twist: tuple[float, float, float]) -> None:
        self.twist = twist
        self.plans: list[np.ndarray] = []
        self.calls: list[tuple[float, LightReading]] = []

    def see(self, scan: object) -> None:
        pass

    def command(
        self, t: float, x: float, y: float, yaw: float, reading: LightReading
    ) -> tuple[float, float, float]:
        self.calls.append((t, reading))
        return self.twist


def _node(
    tmp_path: Path, twist: tuple[float, float, float], **kw: object
) -> Iterator[tuple[LoopbackRobot, FixedCommand, PolicyNode]]:
    settings, ns = fresh_settings()
    config = DriveConfig(tmp_path, domain_id=settings.domain_id, dds_config="loopback", namespace=ns, **kw)  # type: ignore[arg-type]
    controller = FixedCommand(twist)
    rooms: list[Room] = []

    def make(room: Room) -> FixedCommand:
        rooms.append(room)
        return controller

    node = PolicyNode(Bus(settings), config, make)
    stop = threading.Event()
    thread = threading.Thread(target=node.run, args=(stop,), daemon=True)
    robot = LoopbackRobot(settings, ns)
    thread.start()
    try:
        robot.connect()
        yield robot, controller, node
    finally:
        stop.set()
        thread.join(5)
    assert not thread.is_alive()


@pytest.fixture
def fast_node(tmp_path: Path) -> Iterator[tuple[LoopbackRobot, FixedCommand, PolicyNode]]:
    yield from _node(tmp_path, (3.0, -2.0, 5.0))


def _moving(states: list[dict]) -> list[dict]:
    return [s for s in states if s["hold"] is None]


def test_commands_are_clamped_to_the_go1_profile(
    fast_node: tuple[LoopbackRobot, FixedCommand, PolicyNode],
) -> None:
    robot, controller, _ = fast_node
    states = robot.run_for(1.0)
    moving = _moving(states)
    assert len(moving) >= 5, states[-3:]
    assert all(s["cmd"] == [1.5, -0.8, 1.2] for s in moving)
    assert all(s["cmd"] == [0.0, 0.0, 0.0] for s in states if s["hold"] is not None)
    assert controller.calls and not controller.calls[-1][1].visible  # NaN detection: nothing seen


def test_sim_profile_clamps_tighter(tmp_path: Path) -> None:
    for robot, _, _ in _node(tmp_path, (-3.0, 2.0, -5.0), profile="go1-sim"):
        moving = _moving(robot.run_for(0.8))
        assert moving and all(s["cmd"] == [-0.6, 0.3, -1.0] for s in moving)


def test_stale_odometry_stops_within_max_age(
    fast_node: tuple[LoopbackRobot, FixedCommand, PolicyNode],
) -> None:
    robot, _, _ = fast_node
    before = robot.run_for(0.8)
    assert _moving(before)
    after = robot.run_for(1.0, odom=False)  # detections keep coming, odometry has stopped
    # never a moving command on odometry older than 300 ms, and the stop comes at the first tick after
    assert all(s["odom_age_s"] <= 0.3 for s in _moving(before + after))
    stale = [s for s in after if s["hold"] == "stale_odometry"]
    assert stale and stale[-1]["cmd"] == [0.0, 0.0, 0.0]
    assert 0.3 <= stale[0]["odom_age_s"] <= 0.3 + 0.05 + 0.1  # one 20 Hz tick, plus a loaded machine's stall


def test_stale_detections_stop_too(fast_node: tuple[LoopbackRobot, FixedCommand, PolicyNode]) -> None:
    robot, _, _ = fast_node
    assert _moving(robot.run_for(0.6))
    after = robot.run_for(0.8, light=False)
    assert any(s["hold"] == "stale_detections" for s in after)
    assert all(s["detection_age_s"] <= 0.3 for s in _moving(after))


def test_estop_holds_the_robot_until_released(
    fast_node: tuple[LoopbackRobot, FixedCommand, PolicyNode],
) -> None:
    robot, _, _ = fast_node
    assert _moving(robot.run_for(0.5))
    robot.stop.write(m.Bool(True))
    states = robot.run_for(0.8)
    held = [s for s in states if s["hold"] == "estop"]
    assert len(held) >= 5
    first = states.index(held[0])
    assert all(s["hold"] == "estop" and s["cmd"] == [0.0, 0.0, 0.0] for s in states[first:])
    robot.stop.write(m.Bool(False))
    assert _moving(robot.run_for(0.5))


def test_node_without_odometry_stays_still(fast_node: tuple[LoopbackRobot, FixedCommand, PolicyNode]) -> None:
    robot, controller, _ = fast_node
    states = robot.run_for(0.5, odom=False)
    assert states and all(s["hold"] == "no_odometry" and s["mode"] == "waiting" for s in states)
    assert controller.calls == []


def test_drive_stops_cleanly_on_sigterm(small_policy: Path) -> None:
    settings, ns = fresh_settings()
    robot = LoopbackRobot(settings, ns)
    args = ["drive", str(small_policy), "--dds-config", "loopback", "--domain-id", str(settings.domain_id)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "pipeline", *args, "--namespace", ns, "--room", "8,6"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    try:
        robot.connect(proc)
        states = robot.run_for(1.5)
        moving = _moving(states)
        assert moving and moving[-1]["mode"] == "search"  # nothing seen: it turns on the spot
        assert moving[-1]["cmd"][2] != 0.0
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err.decode()
    assert b"drive: stopped after" in out
    time.sleep(0.2)
    last = robot.cmd.take()
    tail = [s for s in robot.states() if s["hold"] == "stopped"]
    assert tail and tail[-1]["cmd"] == [0.0, 0.0, 0.0]
    assert last == [] or (last[-1].linear.x == 0.0 and last[-1].angular.z == 0.0)


def test_a_node_that_cannot_start_fails_the_episode_in_one_line(tmp_path: Path) -> None:
    settings, _ = fresh_settings()
    room = default_suite(0, 0, 1)[0]
    with pytest.raises(
        DdsError, match=r"the policy node exited \(1\): .*no policy.json.*\(log .*h00__policy.log\)"
    ):
        open_bridge(
            room,
            "policy",
            tmp_path / "missing",
            None,
            options={},
            settings=settings,
            workdir=tmp_path,
            bag=None,
        )  # type: ignore[arg-type]
