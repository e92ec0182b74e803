"""The light sensor: bearing and range to the light, with noise, blocked by walls and obstacles.

The sensor sits at the trunk's ``head`` site and sees all around (a 360-degree light sensor, as a ring of
photodiodes or an omnidirectional camera would). A reading is taken by casting a ray (``mj_ray``) from
the sensor to the light's current position, restricted to the occluder geom group (walls and obstacles):
if anything is hit more than the bulb's radius before the light (so a light flush on a wall, whose ray
meets the wall at the light itself, stays in view), if the light is dark, or farther than ``max_range``,
nothing is seen. Otherwise

    bearing = atan2(dy, dx) - yaw + N(0, sigma_b^2)          (robot frame, rad)
    range   = |d_xy| * (1 + N(0, sigma_r^2))                 (metres, horizontal)

and the light's room-frame position estimate is ``p + range * (cos(yaw + bearing), sin(yaw + bearing))``;
the robot knows its own planar pose (odometry plus the room map, as in the paper's demo).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from stages.validate_go1.scene import LIGHT_RADIUS, OCCLUDER_GROUP, Scene

__all__ = ["LightReading", "LightSensor"]


@dataclass(frozen=True)
class LightReading:
    """One reading; ``visible`` False means the light was occluded or out of range."""

    visible: bool
    bearing: float = 0.0  # rad, robot frame, counter-clockwise from the trunk's x axis
    range: float = 0.0  # m, horizontal
    estimate: tuple[float, float] = (0.0, 0.0)  # the light's position in the room frame, m


@dataclass
class LightSensor:
    """Noisy light sensor on a scene; ``rng`` draws the noise (pass a seeded generator)."""

    scene: Scene
    rng: np.random.Generator
    bearing_sigma: float = 0.03  # rad
    range_sigma: float = 0.05  # relative
    max_range: float = 20.0  # m

    def __post_init__(self) -> None:
        groups = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        groups[OCCLUDER_GROUP] = 1
        self._groups = groups
        self._hit = np.zeros(1, dtype=np.int32)

    def light(self, data: mujoco.MjData) -> np.ndarray:
        """The light's current position (its mocap body's)."""
        return np.asarray(data.mocap_pos[self.scene.light_mocap], dtype=float)

    def line_of_sight(self, data: mujoco.MjData) -> bool:
        """Whether the ray from the sensor reaches the light's bulb unblocked."""
        origin = data.site_xpos[self.scene.head].copy()
        delta = self.light(data) - origin
        dist = float(np.linalg.norm(delta))
        if dist < 1e-6:
            return True
        hit = mujoco.mj_ray(self.scene.model, data, origin, delta / dist, self._groups, 1, -1, self._hit)
        return bool(hit < 0 or hit >= dist - LIGHT_RADIUS)

    def read(self, data: mujoco.MjData, x: float, y: float, yaw: float, *, lit: bool = True) -> LightReading:
        """A reading for the robot at planar pose ``(x, y, yaw)``; ``lit`` False: the light is dark."""
        light = self.light(data)
        dx, dy = float(light[0] - x), float(light[1] - y)
        dist = math.hypot(dx, dy)
        if not lit or dist > self.max_range or not self.line_of_sight(data):
            return LightReading(False)
        noise_b, noise_r = self.rng.standard_normal(2)
        bearing = math.atan2(dy, dx) - yaw + self.bearing_sigma * noise_b
        bearing = math.atan2(math.sin(bearing), math.cos(bearing))
        rng_m = max(0.0, dist * (1.0 + self.range_sigma * noise_r))
        heading = yaw + bearing
        return LightReading(
            True, bearing, rng_m, (x + rng_m * math.cos(heading), y + rng_m * math.sin(heading))
        )
