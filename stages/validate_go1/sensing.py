"""The light sensor: bearing and range to the light, in a forward field of view, with noise, blocked by walls
and obstacles.

The sensor sits at the trunk's ``head`` site and looks along the trunk's heading, with the field of view
training uses (``stages.common.nav.observation.ViewSpec``, the team's contract B: a half angle either side
of the heading, 45.8 degrees by default, DeFINE's screen, and an optional maximum range; the robot's runs
pass the policy artifact's own). A reading is taken by casting a ray (``mj_ray``) from the sensor to the
light's current position, restricted to the occluder geom group (walls and obstacles). Nothing is seen if
the light is dark, outside the view (training's rule, ``ViewSpec.in_view``, from the head), or if
anything is hit more than the bulb's radius before the light (so a light flush on a wall, whose ray meets
the wall at the light itself, stays in view).
Otherwise, with ``h`` the head's planar position and ``d = light - h``,

    bearing = atan2(dy, dx) - yaw + N(0, sigma_b^2)          (robot frame, rad)
    range   = |d_xy| * (1 + N(0, sigma_r^2))                 (metres, horizontal)

and the light's room-frame position estimate is ``h + range * (cos(yaw + bearing), sin(yaw + bearing))``;
the robot knows its own planar pose (odometry, as in the paper's demo), hence where its head is.

Every sensor (this one and :class:`~stages.validate_go1.camera.CameraSensor`) satisfies :class:`Sensor`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import mujoco
import numpy as np

from stages.common.nav.observation import ViewSpec
from stages.validate_go1.scene import LIGHT_RADIUS, OCCLUDER_GROUP, Scene

__all__ = [
    "HeadSensor",
    "LightReading",
    "LightSensor",
    "Sensor",
    "ViewSpec",
    "in_field",
    "reading_at",
    "view_of",
]


@dataclass(frozen=True)
class LightReading:
    """One reading; ``visible`` False means the light was dark, outside the view, occluded or too far."""

    visible: bool
    bearing: float = 0.0  # rad, robot frame, counter-clockwise from the trunk's x axis
    range: float = 0.0  # m, horizontal
    estimate: tuple[float, float] = (0.0, 0.0)  # the light's position in the room frame, m


class Sensor(Protocol):
    """What the episode loop reads the light with (every ``decide_dt``)."""

    def read(
        self, data: mujoco.MjData, x: float, y: float, yaw: float, *, lit: bool = True
    ) -> LightReading: ...


def in_field(view: ViewSpec, head: tuple[float, float], yaw: float, point: tuple[float, float]) -> bool:
    """Whether ``point`` is in ``view`` from ``head`` facing ``yaw``: training's rule (``ViewSpec.in_view``:
    the bearing off the heading within the half angle, the distance within the range), for one point."""
    dx, dy = point[0] - head[0], point[1] - head[1]
    off = abs((math.atan2(dy, dx) - yaw + math.pi) % (2 * math.pi) - math.pi)
    if off > math.radians(view.half_angle_deg) + 1e-12:
        return False
    return view.max_range_m is None or math.hypot(dx, dy) <= view.max_range_m


def view_of(policy: Any) -> ViewSpec:
    """The field of view a policy was trained with (its feature spec's, contract B), else the default."""
    try:
        view = policy.features.sightings.view
    except (AttributeError, KeyError, ValueError):
        return ViewSpec()
    return view if isinstance(view, ViewSpec) else ViewSpec()


def wrap(angle: float) -> float:
    """``angle`` in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def reading_at(head: tuple[float, float], yaw: float, bearing: float, range_m: float) -> LightReading:
    """A visible reading from the head at ``head`` heading ``yaw``, with its room-frame estimate."""
    bearing, range_m = wrap(bearing), max(0.0, range_m)
    heading = yaw + bearing
    return LightReading(
        True, bearing, range_m, (head[0] + range_m * math.cos(heading), head[1] + range_m * math.sin(heading))
    )


class HeadSensor:
    """A sensor at the head: :meth:`read` is the loop's call, :meth:`sense` the sensor's own work."""

    def sense(self, data: mujoco.MjData, yaw: float, *, lit: bool = True) -> LightReading:
        raise NotImplementedError

    def read(
        self,
        data: mujoco.MjData,
        x: float,  # noqa: ARG002 - the head's position comes from the simulation's site
        y: float,  # noqa: ARG002
        yaw: float,
        *,
        lit: bool = True,
    ) -> LightReading:
        """A reading for the robot at ``(x, y)`` heading ``yaw``; ``lit`` False: the light is dark."""
        return self.sense(data, yaw, lit=lit)


@dataclass
class LightSensor(HeadSensor):
    """Noisy light sensor on a scene; ``rng`` draws the noise (pass a seeded generator)."""

    scene: Scene
    rng: np.random.Generator
    view: ViewSpec = field(default_factory=ViewSpec)
    bearing_sigma: float = 0.03  # rad
    range_sigma: float = 0.05  # relative

    def __post_init__(self) -> None:
        groups = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        groups[OCCLUDER_GROUP] = 1
        self._groups = groups
        self._hit = np.zeros(1, dtype=np.int32)

    def light(self, data: mujoco.MjData) -> np.ndarray:
        """The light's current position (its mocap body's)."""
        return np.asarray(data.mocap_pos[self.scene.light_mocap], dtype=float)

    def head(self, data: mujoco.MjData) -> tuple[float, float]:
        """The sensor's planar position (room frame)."""
        p = data.site_xpos[self.scene.head]
        return float(p[0]), float(p[1])

    def line_of_sight(self, data: mujoco.MjData) -> bool:
        """Whether the ray from the sensor reaches the light's bulb unblocked (whatever the view)."""
        origin = data.site_xpos[self.scene.head].copy()
        delta = self.light(data) - origin
        dist = float(np.linalg.norm(delta))
        if dist < 1e-6:
            return True
        hit = mujoco.mj_ray(self.scene.model, data, origin, delta / dist, self._groups, 1, -1, self._hit)
        return bool(hit < 0 or hit >= dist - LIGHT_RADIUS)

    def truth(self, data: mujoco.MjData, yaw: float, *, lit: bool = True) -> LightReading:
        """The noise-free reading: what a perfect sensor with the same view would report."""
        hx, hy = self.head(data)
        lx, ly = (float(v) for v in self.light(data)[:2])
        if not lit or not in_field(self.view, (hx, hy), yaw, (lx, ly)) or not self.line_of_sight(data):
            return LightReading(False)
        return LightReading(
            True, wrap(math.atan2(ly - hy, lx - hx) - yaw), math.hypot(lx - hx, ly - hy), (lx, ly)
        )

    def sense(self, data: mujoco.MjData, yaw: float, *, lit: bool = True) -> LightReading:
        """A reading for the robot heading ``yaw`` (module doc); ``lit`` False: the light is dark."""
        true = self.truth(data, yaw, lit=lit)
        if not true.visible:
            return true
        noise_b, noise_r = self.rng.standard_normal(2).tolist()
        bearing = true.bearing + self.bearing_sigma * noise_b
        return reading_at(self.head(data), yaw, bearing, true.range * (1.0 + self.range_sigma * noise_r))
