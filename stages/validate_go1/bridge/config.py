"""``miracle drive POLICY``'s settings: the node's rates, safety limits, DDS domain, QoS and room."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from stages.common.ros2.names import MAX_DOMAIN_ID
from stages.validate_go1.bridge.profile import PROFILES
from stages.validate_go1.errors import Go1ConfigError

__all__ = ["DriveConfig", "parse_room"]

QosChoice = Literal["sensor", "reliable"]


def parse_room(text: str) -> tuple[float, float]:
    """``"10,8"`` -> ``(10.0, 8.0)`` metres."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2:
        raise ValueError(f"{text!r}: give the room as WIDTH,DEPTH in metres, e.g. 10,10")
    w, h = float(parts[0]), float(parts[1])
    return w, h


@dataclass(frozen=True)
class DriveConfig:
    """The policy node (docs/DEPLOY.md). Every ``rate_hz`` it publishes ``/cmd_vel``: the policy's latest
    command clamped to ``profile``, or zero while ``/miracle/stop`` holds, before the first odometry, or
    when the newest odometry or detection is older than ``max_age_s``. The policy decides ``decide_hz``
    times a second (the rate its navigator was built for). ``room`` is the room (centred on the ``odom``
    frame's origin) unless ``wait_map`` waits for ``/map`` (its extent and occupied cells). With
    ``sim_time`` the node runs lock-step on ``/clock`` (a simulated robot). ``namespace`` prefixes every
    topic (``/go1`` gives ``/go1/cmd_vel``). ``duration_s`` > 0 stops the node after that many seconds.
    """

    policy: Path = field(
        metadata={"help": "policy folder written by `miracle export`", "positional": True, "flag": "POLICY"}
    )
    rate_hz: float = field(default=20.0, metadata={"help": "/cmd_vel publishing rate"})
    decide_hz: float = field(default=10.0, metadata={"help": "policy decisions per second"})
    max_age_s: float = field(
        default=0.3, metadata={"help": "stop when odometry or detections are older than this (s)"}
    )
    profile: str = field(
        default="go1", metadata={"help": "robot velocity limits", "choices": tuple(PROFILES)}
    )
    domain_id: int = field(default=0, metadata={"help": "DDS domain id (ROS_DOMAIN_ID)"})
    dds_config: str = field(
        default="system",
        metadata={"help": "CycloneDDS config: system, loopback (this machine only) or an XML file"},
    )
    cmd_qos: QosChoice = field(
        default="sensor", metadata={"help": "/cmd_vel QoS: sensor (best effort, depth 1) or reliable"}
    )
    input_qos: QosChoice = field(
        default="sensor", metadata={"help": "QoS of the /odom and detection subscriptions"}
    )
    namespace: str = field(default="", metadata={"help": "topic namespace, e.g. /go1"})
    room: tuple[float, float] = field(
        default=(10.0, 10.0),
        metadata={"help": "room WIDTH,DEPTH in metres (DeFINE's is 10,10)", "parse": parse_room},
    )
    wait_map: bool = field(default=False, metadata={"help": "wait for /map and take the room from it"})
    scan: bool = field(
        default=False, metadata={"help": "wait for /scan (with /tf odom->head) every decision"}
    )
    sim_time: bool = field(default=False, metadata={"help": "lock-step on /clock (a simulated robot)"})
    step_timeout_s: float = 10.0  # lock-step: how long to wait for the robot's odometry and detection
    duration_s: float = field(default=0.0, metadata={"help": "stop after this many seconds (0: on a signal)"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "policy", Path(self.policy))
        object.__setattr__(self, "room", (float(self.room[0]), float(self.room[1])))
        ns = self.namespace
        checks = [
            (0 < self.rate_hz <= 1000, f"--rate-hz {self.rate_hz}: must be in (0, 1000]"),
            (0 < self.decide_hz <= self.rate_hz, f"--decide-hz {self.decide_hz}: must be in (0, rate-hz]"),
            (0 < self.max_age_s <= 10, f"--max-age-s {self.max_age_s}: must be in (0, 10]"),
            (self.profile in PROFILES, f"--profile {self.profile!r}: use one of {', '.join(PROFILES)}"),
            (
                0 <= self.domain_id <= MAX_DOMAIN_ID,
                f"--domain-id {self.domain_id}: must be 0-{MAX_DOMAIN_ID}",
            ),
            (ns == "" or (ns.startswith("/") and not ns.endswith("/")), f"--namespace {ns!r}: like /go1"),
            (all(2 <= v <= 100 for v in self.room), f"--room {self.room}: each side 2-100 m"),
            (self.duration_s >= 0, f"--duration-s {self.duration_s}: must be >= 0"),
        ]
        for ok, msg in checks:
            if not ok:
                raise Go1ConfigError(msg)

    def topic(self, name: str) -> str:
        return self.namespace + name
