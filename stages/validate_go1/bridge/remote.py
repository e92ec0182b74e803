"""The simulated Go1 as a ROS 2 robot: a ``Controller`` for the episode loop that asks the policy node.

:func:`open_bridge` starts the node (:mod:`.sim_node`) in its own process and returns a
:class:`RemoteController`. The episode loop (``episode.run_episode``, unchanged) calls its ``command`` at
every decision tick with the pose and the light reading; it publishes, in this order, the detection
(``PointStamped``: the light's estimated position in ``base_link``, NaN when nothing is seen), ``/odom``
(the trunk's pose and twist from the simulation), then ``/clock`` at the same stamp, and waits for the
node's ``/miracle/state`` carrying
that stamp and the ``/cmd_vel`` and plans it counts. The Twist received is the command the gait follows,
through the same shaping as in-process (the gait's own clipping and rate limits). Lock-step on
``/clock`` makes the run independent of load: nothing advances until the node has answered.

Every message sent and received is recorded (:class:`~stages.common.ros2.bag.BagRecorder`) with ``/tf``
(``odom`` -> ``base_link``) beside ``/odom``. Topics are under a namespace unique to the episode (the
recording drops it), ``/clock`` included, on ``DdsSettings`` (the loopback-only config by default), so
episodes running at once on one domain never hear each other.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from stages.common.io.atomic import atomic_write_json
from stages.common.ros2 import convert as cv
from stages.common.ros2 import msgs as m
from stages.common.ros2 import names
from stages.common.ros2.bag import BagRecorder
from stages.common.ros2.dds import Bus, DdsError, DdsSettings, matched
from stages.validate_go1.bridge.config import DriveConfig
from stages.validate_go1.bridge.layout import LAYOUT_FILE, robot_run_layout
from stages.validate_go1.episode import Controller
from stages.validate_go1.gait import Twist
from stages.validate_go1.mapping import RangeScan
from stages.validate_go1.navigator import Mode
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.sensing import LightReading

__all__ = ["BRIDGES", "UNBRIDGED", "RemoteController", "bridged", "open_bridge"]

BRIDGES = ("none", "dds")
_NS = 1_000_000_000
_NAN = math.nan


def laser_scan(ns: int, scan: RangeScan, yaw: float) -> tuple[m.LaserScan, m.TFMessage]:
    """A 360-degree scan whose first ray is along the trunk's heading, as ``/scan`` (frame ``head``) and
    the ``odom`` -> ``head`` transform at its origin."""
    n = len(scan.ranges)
    header = m.Header(cv.stamp(ns), names.HEAD_FRAME)
    msg = m.LaserScan(
        header,
        angle_min=float(scan.angles[0] - yaw),
        angle_max=float(scan.angles[-1] - yaw),
        angle_increment=2 * math.pi / n,
        range_min=0.0,
        range_max=float(scan.max_range),
        ranges=[float(r) for r in scan.ranges],
    )
    qz, qw = math.sin(yaw / 2), math.cos(yaw / 2)
    tf = m.TransformStamped(
        m.Header(cv.stamp(ns), names.ODOM_FRAME),
        names.HEAD_FRAME,
        m.Transform(m.Vector3(scan.origin[0], scan.origin[1], 0.0), m.Quaternion(0.0, 0.0, qz, qw)),
    )
    return msg, m.TFMessage([tf])


@dataclass
class RemoteController:
    """The policy node seen from the simulation (module doc)."""

    bus: Bus
    data: mujoco.MjData
    namespace: str
    process: subprocess.Popen[bytes]
    log: Path
    recorder: BagRecorder | None = None
    timeout_s: float = 30.0
    mode: Mode = Mode.SEARCH
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        t = self.namespace
        self.light_out = self.bus.writer(t + names.LIGHT, m.PointStamped, "reliable")
        self.odom_out = self.bus.writer(t + names.ODOM, m.Odometry, "reliable")
        self.clock_out = self.bus.writer(t + names.CLOCK, m.Clock, "reliable")
        self.cmd_in = self.bus.inbox(t + names.CMD_VEL, m.Twist, "reliable")
        self.plan_in = self.bus.inbox(t + names.PLAN, m.Path, "reliable")
        self.state_in = self.bus.inbox(t + names.STATE, m.String, "reliable")
        self.scan_out = self.bus.writer(t + names.SCAN, m.LaserScan, "reliable")
        self.tf_out = self.bus.writer(t + names.TF, m.TFMessage, "reliable")
        self.cmds = 0
        self.twist: Twist = (0.0, 0.0, 0.0)
        self._scan: RangeScan | None = None

    def connect(self) -> None:
        """Wait until the node's readers and writers have matched ours."""
        end = time.monotonic() + self.timeout_s
        writers = (self.light_out, self.odom_out, self.clock_out, self.scan_out, self.tf_out)
        inboxes = (self.cmd_in, self.plan_in, self.state_in)
        while time.monotonic() < end:
            self._alive()
            if all(matched(w) for w in writers) and all(matched(i.reader) for i in inboxes):
                return
            time.sleep(0.02)
        raise DdsError(f"the policy node did not appear on DDS within {self.timeout_s:g} s (log {self.log})")

    def see(self, scan: RangeScan) -> None:
        """Keep the range scan for the next :meth:`command`, which sends it as ``/scan`` in ``head`` with
        ``/tf`` ``odom`` -> ``head`` (where it was taken)."""
        self._scan = scan

    def _alive(self) -> None:
        if self.process.poll() is not None:
            tail = self.log.read_text(encoding="utf-8", errors="replace").strip().splitlines()[-1:]
            raise DdsError(
                f"the policy node exited ({self.process.returncode}): {' '.join(tail)} (log {self.log})"
            )

    def _record(self, topic: str, msg: Any) -> None:
        if self.recorder is not None:
            self.recorder.write(topic, msg)

    def command(self, t: float, x: float, y: float, yaw: float, reading: LightReading) -> Twist:
        """Publish this tick's detection, odometry and clock; return the node's ``/cmd_vel`` for it."""
        ns = round(t * _NS)
        header = m.Header(cv.stamp(ns), names.BASE_FRAME)
        if reading.visible:  # the light's room-frame estimate in base_link (the sensor sits at the head)
            dx, dy = reading.estimate[0] - x, reading.estimate[1] - y
            c, si = math.cos(yaw), math.sin(yaw)
            point = m.Point(c * dx + si * dy, -si * dx + c * dy, 0.0)
        else:
            point = m.Point(_NAN, _NAN, _NAN)
        detection = m.PointStamped(header, point)
        d = self.data
        odom = cv.odometry(
            ns,
            float(d.qpos[0]),
            float(d.qpos[1]),
            float(d.qpos[2]),
            quat_wxyz=d.qpos[3:7],
            velocity=d.qvel[:6],
        )
        clock = m.Clock(cv.stamp(ns))
        if self._scan is not None:
            scan, head = laser_scan(ns, self._scan, yaw)
            self.tf_out.write(head)
            self.scan_out.write(scan)
            self._record(names.SCAN, scan)
            self._record(names.TF, head)
            self._scan = None
        self.light_out.write(detection)
        self.odom_out.write(odom)
        self.clock_out.write(clock)
        for topic, msg in ((names.LIGHT, detection), (names.ODOM, odom), (names.TF, cv.transform(odom))):
            self._record(topic, msg)
        self._record(names.CLOCK, clock)
        state = self._answer(ns)
        self.mode = Mode(state["mode"]) if state["mode"] in Mode._value2member_map_ else Mode.SEARCH
        return self.twist

    def _answer(self, ns: int) -> dict[str, Any]:
        """The node's state for stamp ``ns``, once its ``/cmd_vel`` and plans are in."""
        end = time.monotonic() + self.timeout_s
        state: dict[str, Any] | None = None
        while True:
            for msg in self.state_in.take():
                self._record(names.STATE, msg)
                s = json.loads(msg.data)
                if s.get("stamp_ns") == ns:
                    state = s
            for twist in self.cmd_in.take():
                self._record(names.CMD_VEL, twist)
                self.cmds += 1
                self.twist = cv.twist_tuple(twist)
            for plan in self.plan_in.take():
                self._record(names.PLAN, plan)
                self.plans.append(np.asarray([(p.pose.position.x, p.pose.position.y) for p in plan.poses]))
            if state is not None and self.cmds >= state["cmds"] and len(self.plans) >= state["plans"]:
                return state
            if time.monotonic() > end:
                self._alive()
                raise DdsError(
                    f"the policy node did not answer t={ns / _NS:.2f} s within {self.timeout_s:g} s"
                )
            if not self.state_in.wait(0.05):
                self._alive()  # a node that died fails the episode now, not after the timeout

    def close(self) -> None:
        """Stop the node (SIGTERM, then kill after 10 s) and finish the recording."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.recorder is not None:
            self.recorder.close()


def open_bridge(
    scenario: Scenario,
    controller: str,
    policy: Path,
    data: mujoco.MjData,
    *,
    options: dict[str, Any],
    settings: DdsSettings,
    workdir: Path,
    bag: Path | None,
) -> RemoteController:
    """Start the node for one episode and connect to it (module doc); ``close()`` it after the episode."""
    tag = f"{scenario.name}__{controller}"
    namespace = f"/sim_{os.getpid()}_{time.monotonic_ns() % 10**9}"
    workdir.mkdir(parents=True, exist_ok=True)
    node = DriveConfig(
        policy,
        domain_id=settings.domain_id,
        dds_config=settings.config,
        cmd_qos="reliable",
        input_qos="reliable",
        namespace=namespace,
        room=scenario.room_size,
        sim_time=True,
        scan=True,
    )
    job = workdir / f"{tag}.json"
    node_fields = {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(node).items()}
    job.write_text(
        json.dumps(
            {
                "scenario": scenario.to_dict(),
                "controller": controller,
                "options": options,
                "node": node_fields,
            }
        )
    )
    log = workdir / f"{tag}.log"
    with log.open("wb") as out:
        process = subprocess.Popen(  # noqa: S603 - our own module with this interpreter
            [sys.executable, "-m", "stages.validate_go1.bridge.sim_node", str(job)],
            stdout=out,
            stderr=subprocess.STDOUT,
            cwd=Path(__file__).resolve().parents[3],
        )
    bus = Bus(settings)
    recorder = BagRecorder(bag) if bag is not None else None
    remote = RemoteController(bus, data, namespace, process, log, recorder)
    try:
        remote.connect()
    except BaseException:
        remote.close()
        raise
    return remote


# every controller but the random walk, whose draws share the light sensor's generator in-process
UNBRIDGED = ("random",)


@contextmanager
def bridged(
    bridge: str,
    controller: Controller,
    scenario: Scenario,
    *,
    name: str,
    options: dict[str, Any],
    policy: Path,
    data: mujoco.MjData,
    domain_id: int,
    out: Path,
    record: bool,
) -> Iterator[Controller]:
    """``controller`` itself (``bridge`` ``none``, or the random walk), else the same controller
    (``make_controller(name, scenario, policy, rng, **options)``) as a policy node in its own process over
    DDS on the loopback-only config, recorded to ``out/bags/`` (and its Foxglove layout) when ``record``;
    node logs and job files go to ``out/bridge/``."""
    if bridge == "none" or name in UNBRIDGED:
        yield controller
        return
    tag = f"{scenario.name}__{name}"
    if record:
        atomic_write_json(out / "bags" / LAYOUT_FILE, robot_run_layout())
    remote = open_bridge(
        scenario,
        name,
        policy,
        data,
        options=options,
        settings=DdsSettings(domain_id, "loopback"),
        workdir=out / "bridge",
        bag=out / "bags" / tag if record else None,
    )
    try:
        yield remote
    finally:
        remote.close()
