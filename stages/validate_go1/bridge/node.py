"""The policy node: a ``Controller`` (the Go1 navigator) on ROS 2 topics, with the safety gate.

Inputs (:mod:`stages.common.ros2.names`): ``/odom``, the light detections (``PointStamped`` in
``base_link``; a NaN point means "looked, saw nothing": detections are a heartbeat, so a silent detector
stops the robot like silent odometry), ``/miracle/stop``, optionally ``/map``, and with ``sim_time``
``/clock``. Outputs: ``/cmd_vel`` (every tick), the plan (``/miracle/plan``, each new plan), the state
(``/miracle/state``, JSON, every tick: time, mode, the command sent, why it is held, input ages, counts).

Two loops, one step (:meth:`PolicyNode.tick`):

- **wall clock** (:meth:`PolicyNode.run`, a real robot): every ``1 / rate_hz`` s take what arrived, decide
  every ``1 / decide_hz`` s (the reading is the newest detection since the last decision), publish. Ages
  are measured on this machine's monotonic clock from when a message arrived, so the robot's and this
  machine's clocks need not agree;
- **lock-step** (:meth:`PolicyNode.run_lockstep`, ``sim_time``): each ``/clock`` message is one tick at that
  time; the node waits for the odometry and the detection stamped with it (the simulated robot sends both
  before the clock) and answers with one ``/cmd_vel`` and one state carrying that stamp. The simulation
  waits for the answer, so the exchange is the in-process one however loaded the machine is; only the
  float round trip of the detection (bearing and range through a point) differs.

The controller is built at the first decision, from the room (``DriveConfig.room`` or the map) and the
pose of the first odometry. On stop (SIGINT, SIGTERM, ``duration_s``) the node publishes zero velocity.
"""

from __future__ import annotations

import json
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from cyclonedds.util import duration

from stages.common.ros2 import convert as cv
from stages.common.ros2 import msgs as m
from stages.common.ros2 import names
from stages.common.ros2.dds import Bus
from stages.validate_go1.bridge.config import DriveConfig
from stages.validate_go1.bridge.grid import Box, room_from_grid
from stages.validate_go1.bridge.profile import profile
from stages.validate_go1.bridge.safety import ZERO, Gate
from stages.validate_go1.episode import Controller
from stages.validate_go1.mapping import RangeScan
from stages.validate_go1.sensing import LightReading

__all__ = ["ControllerFactory", "PolicyNode", "Room", "reading_from"]

_NS = 1_000_000_000


@dataclass(frozen=True)
class Room:
    size: tuple[float, float]
    obstacles: tuple[Box, ...]
    start: tuple[float, float, float]  # the first odometry's x, y, yaw


ControllerFactory = Callable[[Room], Controller]


def reading_from(det: m.PointStamped | None, x: float, y: float, yaw: float) -> LightReading:
    """The navigator's light reading from a detection (in ``base_link``, or else in the room frame)."""
    if det is None or not (math.isfinite(det.point.x) and math.isfinite(det.point.y)):
        return LightReading(False)
    px, py = float(det.point.x), float(det.point.y)
    if det.header.frame_id in ("", names.BASE_FRAME):
        c, s = math.cos(yaw), math.sin(yaw)
        return LightReading(
            True, math.atan2(py, px), math.hypot(px, py), (x + c * px - s * py, y + s * px + c * py)
        )
    bearing = math.atan2(py - y, px - x) - yaw
    bearing = math.atan2(math.sin(bearing), math.cos(bearing))
    return LightReading(True, bearing, math.hypot(px - x, py - y), (px, py))


def range_scan(scan: m.LaserScan, head: m.TransformStamped, yaw: float) -> RangeScan:
    """The navigator's range scan from ``/scan`` (360 degrees from ``angle_min``, in ``head``) taken at
    ``head``'s origin, the rays' room-frame angles from the trunk's ``yaw`` (the head turns with it)."""
    n = len(scan.ranges)
    angles = yaw + float(scan.angle_min) + np.arange(n) * (2 * math.pi / n)
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    origin = (float(head.transform.translation.x), float(head.transform.translation.y))
    return RangeScan(origin, angles, ranges, float(scan.range_max))


class PolicyNode:
    """The node (module doc); ``make`` builds the controller once the room and start are known."""

    def __init__(self, bus: Bus, config: DriveConfig, make: ControllerFactory) -> None:
        self.config, self.make = config, make
        t, inq = config.topic, config.input_qos
        self.cmd_out = bus.writer(t(names.CMD_VEL), m.Twist, config.cmd_qos)
        self.plan_out = bus.writer(t(names.PLAN), m.Path, "reliable")
        self.state_out = bus.writer(t(names.STATE), m.String, "reliable")
        self.odom_in = bus.inbox(t(names.ODOM), m.Odometry, inq)
        self.light_in = bus.inbox(t(names.LIGHT), m.PointStamped, inq)
        self.stop_in = bus.inbox(t(names.STOP), m.Bool, "reliable")
        self.map_in = bus.inbox(t(names.MAP), m.OccupancyGrid, "latched")
        self.scan_in = bus.inbox(t(names.SCAN), m.LaserScan, inq)
        self.tf_in = bus.inbox(t(names.TF), m.TFMessage, inq)
        self.scan: m.LaserScan | None = None  # newest since the last decision
        self.head: m.TransformStamped | None = None
        self.clock_in = bus.inbox(t(names.CLOCK), m.Clock, "reliable") if config.sim_time else None
        self.gate = Gate(profile(config.profile), config.max_age_s)
        self.controller: Controller | None = None
        self.odom: m.Odometry | None = None
        self.odom_at: float | None = None  # when (node clock) the newest odometry came
        self.detection: m.PointStamped | None = None  # newest since the last decision
        self.detection_at: float | None = None
        self.grid: m.OccupancyGrid | None = None
        self.wanted = ZERO  # the controller's latest command
        self.sent = ZERO
        self.cmds = 0
        self.plans = 0
        self._decide_ns = round(_NS / config.decide_hz)
        self._next_decide: int | None = None

    # inputs -------------------------------------------------------------------------------------------
    def take_inputs(self, now: float) -> None:
        """Take what arrived; in wall-clock mode stamp it with ``now``, in sim time with its header."""
        sim = self.config.sim_time
        for odom in self.odom_in.take():
            self.odom, self.odom_at = odom, cv.to_seconds(odom.header.stamp) if sim else now
        for det in self.light_in.take():
            self.detection, self.detection_at = det, cv.to_seconds(det.header.stamp) if sim else now
        for scan in self.scan_in.take():
            self.scan = scan
        for tfs in self.tf_in.take():
            for tf in tfs.transforms:
                if tf.child_frame_id == names.HEAD_FRAME:
                    self.head = tf
        for stop in self.stop_in.take():
            self.gate.estop = bool(stop.data)
        for grid in self.map_in.take():
            self.grid = grid

    def room(self) -> Room | None:
        if self.odom is None or (self.config.wait_map and self.grid is None):
            return None
        if self.grid is not None:
            size, boxes = room_from_grid(self.grid)
        else:
            size, boxes = self.config.room, ()
        return Room(size, boxes, cv.planar_pose(self.odom))

    # one tick -----------------------------------------------------------------------------------------
    def tick(self, now: float, now_ns: int) -> None:
        """Decide when due, then publish one command and the state (inputs already taken)."""
        due = self._next_decide is None or now_ns >= self._next_decide - _NS // 1000
        if due and self.decide(now):
            self._next_decide = now_ns + self._decide_ns
        hold = self.gate.check(now, self.odom_at, self.detection_at)
        self.sent = self.gate.command(self.wanted, hold)
        self.cmd_out.write(cv.twist(*self.sent))
        self.cmds += 1
        plans = self.controller.plans if self.controller is not None else []
        for plan in plans[self.plans :]:
            self.plan_out.write(cv.path(now_ns, plan.tolist()))
        self.plans = len(plans)
        self.publish_state(now, now_ns, hold)

    def decide(self, now: float) -> bool:
        """One controller decision; False while the room or start is unknown."""
        if self.controller is None:
            room = self.room()
            if room is None:
                return False
            self.controller = self.make(room)
        assert self.odom is not None
        x, y, yaw = cv.planar_pose(self.odom)
        reading = reading_from(self.detection, x, y, yaw)
        self.detection = None
        if self.scan is not None and self.head is not None and hasattr(self.controller, "see"):
            self.controller.see(range_scan(self.scan, self.head, yaw))
            self.scan = None
        self.wanted = self.controller.command(now, x, y, yaw, reading)
        return True

    def publish_state(self, now: float, now_ns: int, hold: str | None) -> None:
        def age(at: float | None) -> float | None:
            return None if at is None else round(now - at, 4)

        state = {
            "t": round(now, 6),
            "stamp_ns": now_ns,
            "mode": "waiting" if self.controller is None else self.controller.mode.value,
            "cmd": list(self.sent),
            "hold": hold,
            "odom_age_s": age(self.odom_at),
            "detection_age_s": age(self.detection_at),
            "cmds": self.cmds,
            "plans": self.plans,
            "profile": self.gate.profile.name,
        }
        self.state_out.write(m.String(json.dumps(state, separators=(",", ":"))))

    def halt(self) -> None:
        """Zero velocity, a few times (best effort may drop one), and a last state."""
        self.wanted = self.sent = ZERO
        for _ in range(3):
            self.cmd_out.write(cv.twist(*ZERO))
        now = time.monotonic()
        self.publish_state(now, round(now * _NS), "stopped")
        for writer in (self.cmd_out, self.state_out):  # delivered before the process may exit
            writer.wait_for_acks(duration(seconds=1))

    # loops --------------------------------------------------------------------------------------------
    def run(self, stop: threading.Event) -> None:
        """Wall-clock loop until ``stop`` is set (or ``duration_s``); then :meth:`halt`."""
        period = 1.0 / self.config.rate_hz
        start = time.monotonic()
        end = start + self.config.duration_s if self.config.duration_s > 0 else math.inf
        next_tick = start
        try:
            while not stop.is_set():
                now = time.monotonic()
                if now >= end:
                    break
                if now < next_tick:
                    stop.wait(next_tick - now)
                    continue
                rel = now - start
                self.take_inputs(rel)
                self.tick(rel, round(rel * _NS))
                next_tick = max(next_tick + period, now - period)  # never a burst after a stall
        finally:
            self.halt()

    def run_lockstep(self, stop: threading.Event) -> None:
        """Lock-step on ``/clock`` until ``stop`` is set; then :meth:`halt`."""
        assert self.clock_in is not None
        try:
            while not stop.is_set():
                if not self.clock_in.wait(0.1):
                    continue
                for clock in self.clock_in.take():
                    now_ns = cv.stamp_ns(clock.clock)
                    self.await_inputs(now_ns)
                    self.tick(now_ns / _NS, now_ns)
        finally:
            self.halt()

    def await_inputs(self, now_ns: int) -> None:
        """Take inputs until the odometry and the detection stamped ``now_ns`` are in (or the timeout)."""
        end = time.monotonic() + self.config.step_timeout_s
        while True:
            self.take_inputs(now_ns / _NS)
            odom_ok = self.odom is not None and cv.stamp_ns(self.odom.header.stamp) >= now_ns
            det_ok = self.detection is not None and cv.stamp_ns(self.detection.header.stamp) >= now_ns
            scan_ok = not self.config.scan or (
                self.scan is not None
                and cv.stamp_ns(self.scan.header.stamp) >= now_ns
                and self.head is not None
                and cv.stamp_ns(self.head.header.stamp) >= now_ns
            )
            left = end - time.monotonic()
            if (odom_ok and det_ok and scan_ok) or left <= 0:
                return
            (self.light_in if odom_ok else self.odom_in).wait(min(left, 0.05))
