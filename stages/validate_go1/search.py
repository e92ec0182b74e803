"""The search for the light while nothing has been seen: frontier and visibility driven.

The robot keeps a ``looked`` map of the floor (``cell`` 0.25 m): how many seconds each cell has been in
the light sensor's field of view (``view_half_angle`` either side of the heading, up to ``view_range``)
and not hidden by a wall or box (closer than the range scan's ray at that bearing,
:class:`~stages.validate_go1.mapping.RangeScan`). A cell in view for ``look_s`` seconds is searched; the
light circles its goal at DeFINE's 1 rad/s, so a region watched that long shows a light circling in it.

:meth:`Search.step`:

1. **Look.** At the start and on reaching each place, while at least ``min_cells`` unsearched cells
   farther than 0.5 m are visible from where the robot stands, it turns in place, in one direction:
   towards the sector (of 12, 30 degrees each) that held the most when it began.
2. **Go.** Otherwise it walks to the free place with the best gain per distance: ``gain / (path + 1 m)``,
   ``gain`` the unsearched floor within ``gain_radius`` of the place and no more than ``gain_radius``
   farther from the robot by path than the place (space behind a partition or inside an L-shaped pocket
   stays unsearched, and draws the robot to where it can be seen from, not to the wall's back), ``path`` the
   shortest free path over a lattice of the range map (Dijkstra). It picks again when it gets there, when
   the map changes, or when the place's gain falls below a third of what it was.
3. When less than ``min_gain`` of unsearched floor is left anywhere (or within reach of any place)
   without a sighting (a blinking light, or a light that was
   elsewhere on its circle), the looked map is cleared and the search starts over.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from stages.validate_go1.gait import Twist
from stages.validate_go1.mapping import RangeScan
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.steering import FollowParams, RouteFollower, wrap

__all__ = ["Search"]

Point = tuple[float, float]
_SECTORS = 12
_LATTICE = (
    (1, 0, 1.0),
    (0, 1, 1.0),
    (-1, 0, 1.0),
    (0, -1, 1.0),
    (1, 1, math.sqrt(2)),
    (-1, 1, math.sqrt(2)),
    (-1, -1, math.sqrt(2)),
    (1, -1, math.sqrt(2)),
)


@dataclass
class Search:
    """Frontier and visibility driven search (module doc)."""

    occupancy: Occupancy
    start: Point
    params: FollowParams = field(default_factory=FollowParams)
    view_half_angle: float = math.radians(55.0)
    view_range: float = 20.0
    cell: float = 0.25
    look_s: float = 1.0
    min_cells: int = 4
    gain_radius: float = 2.5
    min_gain: float = 0.5  # m^2

    def __post_init__(self) -> None:
        w, h = self.occupancy.room_size
        self.nx, self.ny = max(1, round(w / self.cell)), max(1, round(h / self.cell))
        xs = -w / 2 + (np.arange(self.nx) + 0.5) * (w / self.nx)
        ys = -h / 2 + (np.arange(self.ny) + 0.5) * (h / self.ny)
        self._gx, self._gy = np.meshgrid(xs, ys, indexing="xy")
        self._looked = np.zeros((self.ny, self.nx))
        self._unread: list[RangeScan] = []  # scans seen but not yet added to the looked map
        self._follower = RouteFollower(self.occupancy, self.params)
        self._scan: RangeScan | None = None
        self.target: Point | None = None
        self._target_gain = 0.0
        self._version = -1
        self._turn = 0.0
        self._dist = np.zeros((self.ny, self.nx))
        self.targets: list[Point] = []  # every place it chose, in order

    # -- what has been seen ------------------------------------------------------------------------------
    def see(self, scan: RangeScan) -> None:
        """Add one tick of the light sensor's view from the scan's origin, facing its first ray (to
        :attr:`looked` when it is next read: once the light is seen the navigator never reads it)."""
        self._scan = scan
        self._unread.append(scan)

    @property
    def looked(self) -> np.ndarray:
        """``(ny, nx)``: seconds each cell has been in view and not hidden, every scan seen so far added
        in the order seen."""
        for scan in self._unread:
            self._add_view(scan)
        self._unread.clear()
        return self._looked

    def _add_view(self, scan: RangeScan) -> None:
        yaw = float(scan.angles[0])
        dx, dy = self._gx - scan.origin[0], self._gy - scan.origin[1]
        dist = np.hypot(dx, dy)
        bearing = np.arctan2(dy, dx)
        off = np.abs((bearing - yaw + np.pi) % (2 * np.pi) - np.pi)
        blocked = scan.range_at(bearing)
        visible = (off <= self.view_half_angle) & (dist <= self.view_range) & (dist < blocked)
        self._looked[visible] += self.params.decide_dt

    def _unsearched(self) -> np.ndarray:
        out: np.ndarray = (self.looked < self.look_s) & self._floor()
        return out

    def _floor(self) -> np.ndarray:
        """Lattice cells whose centre is not inside a sensed wall or box."""
        floor: np.ndarray = np.logical_not(self.occupancy.occupied_at(self._gx, self._gy))
        return floor

    # -- what to do --------------------------------------------------------------------------------------
    def step(self, x: float, y: float, yaw: float) -> Twist:
        """The command while searching (module doc)."""
        unsearched = self._unsearched()
        if unsearched.sum() * self.cell**2 < self.min_gain:
            self.looked[:] = 0.0
            unsearched = self._unsearched()
        if self.target is None or math.dist((x, y), self.target) < self.params.reach:
            turn = self._look(x, y, yaw, unsearched)  # only where it stands still: at the start or a place
            if turn is not None:
                return (0.0, 0.0, turn)
            self._pick(x, y, unsearched)
        elif self._stale(unsearched):
            self._pick(x, y, unsearched)
        if self.target is None:
            return (0.0, 0.0, self.params.max_turn)
        return self._follower.step(x, y, yaw, final=True)

    def _look(self, x: float, y: float, yaw: float, unsearched: np.ndarray) -> float | None:
        """The yaw rate towards the sector with the most visible unsearched cells, or None (module doc)."""
        dx, dy = self._gx[unsearched] - x, self._gy[unsearched] - y
        dist = np.hypot(dx, dy)
        bearing = np.arctan2(dy, dx)
        free = np.inf if self._scan is None else self._scan.range_at(bearing)  # no scan yet: nothing hides
        visible = (dist <= self.view_range) & (dist < free) & (dist > 0.5)
        if visible.sum() < self.min_cells:
            self._turn = 0.0
            return None
        if not self._turn:  # commit to one direction: towards the sector with the most
            sector = np.floor((bearing[visible] + np.pi) / (2 * np.pi / _SECTORS)).astype(np.int64) % _SECTORS
            best = int(np.argmax(np.bincount(sector, minlength=_SECTORS)))
            err = wrap(-np.pi + (best + 0.5) * 2 * np.pi / _SECTORS - yaw)
            self._turn = math.copysign(self.params.max_turn, err)
        return self._turn

    def _stale(self, unsearched: np.ndarray) -> bool:
        assert self.target is not None
        if self.occupancy.version != self._version:
            return True
        return bool(self._gain(unsearched, np.array([self.target]), self._dist)[0] < self._target_gain / 3)

    def _gain(self, unsearched: np.ndarray, points: np.ndarray, dist: np.ndarray | None = None) -> np.ndarray:
        """Unsearched floor (m^2) within ``gain_radius`` of each point ``(K, 2)``; with the path distances
        ``dist`` from the robot (lattice), only cells no more than ``gain_radius`` farther by path than the
        point (so the far side of a wall does not count for a place on this side)."""
        ux, uy = self._gx[unsearched], self._gy[unsearched]
        d2 = (points[:, 0:1] - ux[None, :]) ** 2 + (points[:, 1:2] - uy[None, :]) ** 2
        near = d2 <= self.gain_radius**2
        if dist is not None:
            near &= dist[unsearched][None, :] <= self._lattice_dist(dist, points)[:, None] + self.gain_radius
        return np.asarray(near.sum(axis=1) * self.cell**2, dtype=np.float64)

    def _lattice_dist(self, dist: np.ndarray, points: np.ndarray) -> np.ndarray:
        ix = np.clip(np.round((points[:, 0] - self._gx[0, 0]) / self.cell).astype(np.int64), 0, self.nx - 1)
        iy = np.clip(np.round((points[:, 1] - self._gy[0, 0]) / self.cell).astype(np.int64), 0, self.ny - 1)
        return np.asarray(dist[iy, ix])

    def _pick(self, x: float, y: float, unsearched: np.ndarray) -> None:
        """Walk to the free lattice place with the most unsearched floor per metre (module doc)."""
        self._version = self.occupancy.version
        dist = self._distances(x, y)
        reach = np.isfinite(dist) & (dist > 1.0)
        if not reach.any():
            self.target = None
            return
        points = np.stack([self._gx[reach], self._gy[reach]], axis=-1)
        gain = self._gain(unsearched, points, dist)
        score = gain / (dist[reach] + 1.0)
        k = int(np.argmax(score))
        if gain[k] < self.min_gain:  # what is left is not worth the walk: search it all again
            self.looked[:] = 0.0
            self.target = None
            return
        self.target = (float(points[k, 0]), float(points[k, 1]))
        self._target_gain = float(gain[k])
        self._dist = dist
        self.targets.append(self.target)
        self._follower.set_route(self.occupancy.path((x, y), self.target) or [self.target])

    def _distances(self, x: float, y: float) -> np.ndarray:
        """Shortest free path (m) from ``(x, y)`` to every lattice cell over free cells (inf: unreachable)."""
        free = self.occupancy.free_at(self._gx, self._gy)
        ix = min(self.nx - 1, max(0, int((x - self._gx[0, 0]) / self.cell + 0.5)))
        iy = min(self.ny - 1, max(0, int((y - self._gy[0, 0]) / self.cell + 0.5)))
        dist = np.full((self.ny, self.nx), np.inf)
        dist[iy, ix] = 0.0
        todo = [(0.0, ix, iy)]
        while todo:
            d, cx, cy = heapq.heappop(todo)
            if d > dist[cy, cx]:
                continue
            for ox, oy, step in _LATTICE:
                nx_, ny_ = cx + ox, cy + oy
                if not (0 <= nx_ < self.nx and 0 <= ny_ < self.ny) or not free[ny_, nx_]:
                    continue
                if ox and oy and not (free[cy, nx_] and free[ny_, cx]):
                    continue
                nd = d + step * self.cell
                if nd < dist[ny_, nx_]:
                    dist[ny_, nx_] = nd
                    heapq.heappush(todo, (nd, nx_, ny_))
        return dist
