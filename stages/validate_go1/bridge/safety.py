"""The gate between the policy and ``/cmd_vel``: what may be sent now.

:meth:`Gate.check` gives the reason to hold the robot still, or None: ``estop`` (``/miracle/stop`` said
true), ``no_odometry`` (none yet), ``stale_odometry`` / ``stale_detections`` (the newest is older than
``max_age_s``, 0.3 s by default: under a Go1 driver's 400 ms command watchdog, so the robot stops on the
node's zero before the driver's timeout would stop it). A held robot gets ``(0, 0, 0)``; otherwise the
policy's command clamped to the robot profile (:class:`~stages.validate_go1.bridge.profile.RobotProfile`).
"""

from __future__ import annotations

from dataclasses import dataclass

from stages.validate_go1.bridge.profile import RobotProfile

__all__ = ["ZERO", "Gate"]

ZERO = (0.0, 0.0, 0.0)


@dataclass
class Gate:
    profile: RobotProfile
    max_age_s: float = 0.3
    estop: bool = False

    def check(self, now: float, odom_at: float | None, detection_at: float | None) -> str | None:
        """Why the robot must stand still at ``now`` given when the newest odometry and detection came
        (same clock; None: none yet), or None when it may move."""
        if self.estop:
            return "estop"
        if odom_at is None:
            return "no_odometry"
        if now - odom_at > self.max_age_s:
            return "stale_odometry"
        if detection_at is None or now - detection_at > self.max_age_s:
            return "stale_detections"
        return None

    def command(self, twist: tuple[float, float, float], reason: str | None) -> tuple[float, float, float]:
        return ZERO if reason is not None else self.profile.clamp(*twist)
