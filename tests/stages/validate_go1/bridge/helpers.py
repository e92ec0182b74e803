"""A test robot on DDS (loopback only): publishes odometry and detections, listens to the node."""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import time
from typing import Any

from stages.common.ros2 import convert as cv
from stages.common.ros2 import msgs as m
from stages.common.ros2 import names
from stages.common.ros2.dds import Bus, DdsSettings, wait_matched


def fresh_settings() -> tuple[DdsSettings, str]:
    """A domain and a namespace no other test run uses at the same time."""
    return DdsSettings(random.randint(100, 200), "loopback"), f"/t{os.getpid()}_{random.randint(0, 10**6)}"


class LoopbackRobot:
    def __init__(self, settings: DdsSettings, namespace: str) -> None:
        self.bus = Bus(settings)
        ns = namespace
        self.odom = self.bus.writer(ns + names.ODOM, m.Odometry, "reliable")
        self.light = self.bus.writer(ns + names.LIGHT, m.PointStamped, "reliable")
        self.stop = self.bus.writer(ns + names.STOP, m.Bool, "reliable")
        self.cmd = self.bus.inbox(ns + names.CMD_VEL, m.Twist, "sensor")  # as a Go1 driver
        self.state = self.bus.inbox(ns + names.STATE, m.String, "reliable")
        self.t0 = time.monotonic()

    def connect(self, proc: subprocess.Popen[bytes] | None = None, timeout_s: float = 120.0) -> None:
        """Wait until the node has matched every topic; a node in ``proc`` (a new process that first
        imports the policy's stack, slow on a loaded machine) may take up to ``timeout_s``, but its exit
        fails at once with its stderr."""
        entities = [self.odom, self.light, self.stop, self.cmd.reader, self.state.reader]
        end = time.monotonic() + timeout_s
        while not wait_matched(entities, 1.0):
            if proc is not None and proc.poll() is not None:
                raise AssertionError(f"the node exited ({proc.returncode}): {proc.communicate()[1].decode()}")
            assert time.monotonic() < end, f"the node matched no DDS topics in {timeout_s:.0f} s"

    def publish(self, x: float = 0.0, y: float = 0.0, *, odom: bool = True, light: bool = True) -> None:
        ns = round((time.monotonic() - self.t0) * 1e9)
        if odom:
            self.odom.write(cv.odometry(ns, x, y, 0.28, quat_wxyz=(1.0, 0.0, 0.0, 0.0)))
        if light:
            header = m.Header(cv.stamp(ns), names.BASE_FRAME)
            self.light.write(m.PointStamped(header, m.Point(math.nan, math.nan, math.nan)))

    def states(self) -> list[dict[str, Any]]:
        self.cmd.take()
        return [json.loads(s.data) for s in self.state.take()]

    def run_for(self, seconds: float, **publish: bool) -> list[dict[str, Any]]:
        """Publish at 50 Hz for ``seconds``; the node's states meanwhile."""
        out: list[dict[str, Any]] = []
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.publish(**publish)
            time.sleep(0.02)
            out.extend(self.states())
        return out
