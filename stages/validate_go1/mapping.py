"""The robot's range sensing: a lidar-like scan from its head, into walls and boxes.

:class:`RangeScanner` casts ``n_rays`` horizontal rays (``mujoco.mj_multiRay``) all around from the
trunk's ``head`` site, restricted to the occluder geom group (walls and boxes; the floor is in that group
too but a horizontal ray never meets it), every decision tick. Each ray gives the distance to the first
wall or box within ``max_range`` (``inf``: nothing). This is a documented lidar-like sensor (a 2D lidar
such as the Go1's optional one: 360 degrees, ``n_rays`` = 90, a ray every 4 degrees, 8 m range, range
noise sigma 1 cm), separate from the light sensor's forward field of view.

:class:`RangeScan` is what the controller receives (``Controller.see``): the pose the scan was taken at,
each ray's angle in the room frame and its range. :meth:`~stages.validate_go1.occupancy.Occupancy.add_scan`
turns scans into the map the robot plans on; the scenario's walls and boxes are only the world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from stages.validate_go1.scene import OCCLUDER_GROUP, Scene

__all__ = ["RangeScan", "RangeScanner"]


@dataclass(frozen=True)
class RangeScan:
    """One scan: taken at ``origin`` (x, y, m), rays at room-frame ``angles (N,)`` (rad), ``ranges (N,)``
    (m; ``inf`` where nothing was hit within ``max_range``)."""

    origin: tuple[float, float]
    angles: np.ndarray
    ranges: np.ndarray
    max_range: float

    def range_at(self, bearing: np.ndarray) -> np.ndarray:
        """The range of the ray nearest each room-frame ``bearing`` (rad)."""
        n = len(self.angles)
        step = 2 * math.pi / n
        k = np.round((np.asarray(bearing) - self.angles[0]) / step).astype(np.int64) % n
        return np.asarray(self.ranges[k])


@dataclass
class RangeScanner:
    """Lidar-like scans on a scene (module doc); ``rng`` draws the range noise."""

    scene: Scene
    rng: np.random.Generator
    n_rays: int = 90
    max_range: float = 8.0  # m
    sigma: float = 0.01  # m

    def __post_init__(self) -> None:
        self._groups = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        self._groups[OCCLUDER_GROUP] = 1
        self._offsets = np.arange(self.n_rays) * (2 * math.pi / self.n_rays)
        self._ids = np.zeros(self.n_rays, dtype=np.int32)
        self._dist = np.zeros(self.n_rays, dtype=np.float64)
        self._vec = np.zeros((self.n_rays, 3))  # the rays' directions (z stays 0), rewritten per scan
        self._flat = self._vec.reshape(-1)  # a view: what mj_multiRay reads

    def scan(self, data: mujoco.MjData, yaw: float) -> RangeScan:
        """A scan from the head site, the first ray along the trunk's heading ``yaw``."""
        head = data.site_xpos[self.scene.head]
        angles = yaw + self._offsets
        self._vec[:, 0], self._vec[:, 1] = np.cos(angles), np.sin(angles)
        mujoco.mj_multiRay(
            self.scene.model,
            data,
            head,
            self._flat,
            self._groups,
            1,
            -1,
            self._ids,
            self._dist,
            None,
            self.n_rays,
            self.max_range,
        )
        ranges = np.full(self.n_rays, np.inf)
        hit = (self._ids >= 0) & (self._dist >= 0)
        noisy = self._dist[hit]
        noisy += self.sigma * self.rng.standard_normal(len(noisy))
        np.maximum(0.0, noisy, out=noisy)
        noisy[noisy > self.max_range] = np.inf
        ranges[hit] = noisy
        return RangeScan((float(head[0]), float(head[1])), angles, ranges, self.max_range)
