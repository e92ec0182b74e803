"""Robot profiles: the velocity limits every ``/cmd_vel`` the node publishes is clamped to.

``go1`` (default) uses the command ranges MuJoCo Playground's Go1 joystick policy is trained on
(±1.5 m/s forward, ±0.8 m/s sideways, ±1.2 rad/s yaw): what a Go1 driver or a learned locomotion policy
accepts. ``go1-sim`` is this project's simulated trot (``GaitParams.max_cmd``: 0.6, 0.3, 1.0), the limits to
use for first runs on a real robot. Each limit is symmetric.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from stages.validate_go1.errors import Go1ConfigError

__all__ = ["PROFILES", "RobotProfile", "profile"]


@dataclass(frozen=True)
class RobotProfile:
    name: str
    max_vx: float  # m/s
    max_vy: float  # m/s
    max_wz: float  # rad/s

    def clamp(self, vx: float, vy: float, wz: float) -> tuple[float, float, float]:
        """The command inside the limits; a NaN or infinite component becomes 0 (never sent)."""
        out = []
        for v, lim in ((vx, self.max_vx), (vy, self.max_vy), (wz, self.max_wz)):
            out.append(max(-lim, min(lim, v)) if math.isfinite(v) else 0.0)
        return out[0], out[1], out[2]


PROFILES: dict[str, RobotProfile] = {
    "go1": RobotProfile("go1", 1.5, 0.8, 1.2),
    "go1-sim": RobotProfile("go1-sim", 0.6, 0.3, 1.0),
}


def profile(name: str) -> RobotProfile:
    try:
        return PROFILES[name]
    except KeyError:
        raise Go1ConfigError(f"--profile {name!r}: known robot profiles are {', '.join(PROFILES)}") from None
