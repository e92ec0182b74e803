"""``miracle drive POLICY``: the policy as a ROS 2 node until SIGINT or SIGTERM (docs/DEPLOY.md).

The controller is the validation's policy controller (``baselines.make_controller("policy", ...)``) for the
room the node knows (``--room``, or ``/map`` with ``--wait-map``) and the start pose of the first
odometry; its scenario's goal and light are placeholders the policy never reads (it only sees detections).
"""

from __future__ import annotations

import signal
import threading
from dataclasses import dataclass
from types import FrameType

import numpy as np

from stages.common.nav.policy import Policy
from stages.common.ros2.dds import Bus, DdsSettings
from stages.validate_go1.baselines import make_controller
from stages.validate_go1.bridge.config import DriveConfig
from stages.validate_go1.bridge.node import PolicyNode, Room
from stages.validate_go1.episode import Controller
from stages.validate_go1.scenarios import Scenario

__all__ = ["DriveResult", "PolicyFactory", "drive"]


@dataclass(frozen=True)
class DriveResult:
    commands: int  # /cmd_vel messages published
    plans: int
    mode: str  # the controller's last mode ("waiting": it never started)


@dataclass(frozen=True)
class PolicyFactory:
    """Builds the policy controller once the node knows the room and the start."""

    policy: Policy

    def __call__(self, room: Room) -> Controller:
        x, y, yaw = room.start
        w, h = room.size
        gx, gy = (0.0 if abs(x) > 0.5 else 0.6), 0.0  # a placeholder goal away from the start, never read
        scenario = Scenario(
            name="drive",
            room_size=room.size,
            start=(max(-w / 2 + 0.36, min(w / 2 - 0.36, x)), max(-h / 2 + 0.36, min(h / 2 - 0.36, y)), yaw),
            goal=(gx, gy),
            light=(gx, gy, 1.0),
            obstacles=room.obstacles,
        )
        return make_controller("policy", scenario, self.policy, np.random.default_rng(0))


def drive(config: DriveConfig, stop: threading.Event | None = None) -> DriveResult:
    """Run the node until ``stop`` is set, a signal arrives or ``duration_s`` passes; zero velocity last."""
    policy = Policy.load(config.policy)  # refuses a tampered or foreign artifact before anything moves
    stop = stop or threading.Event()
    bus = Bus(DdsSettings(config.domain_id, config.dds_config))
    node = PolicyNode(bus, config, PolicyFactory(policy))

    def on_signal(signum: int, frame: FrameType | None) -> None:  # noqa: ARG001
        stop.set()

    handled = threading.current_thread() is threading.main_thread()
    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)} if handled else {}
    try:
        (node.run_lockstep if config.sim_time else node.run)(stop)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    mode = "waiting" if node.controller is None else node.controller.mode.value
    return DriveResult(node.cmds, node.plans, mode)
