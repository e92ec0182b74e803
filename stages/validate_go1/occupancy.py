"""Where the Go1's trunk centre may go: the room map with its walls and boxes, and paths through it.

Two maps of the same room (frame ``room``, metres). The robot builds them from its own range scans
(:meth:`Occupancy.add_scan`, :mod:`~stages.validate_go1.mapping`): it starts from the empty floor of the
room's size (the size the policy plans on) and every wall or box a ray hits inside the floor becomes
occupied; cells the rays crossed are ``known`` (traced from the scans when first read: nothing on the
robot's loop reads them). Unknown space counts as free until a scan shows otherwise
(routes are replanned when the map changes: :attr:`Occupancy.version`). An ``Occupancy`` given the
scenario's boxes (``obstacles``) is the true map, used only to score paths (the shortest free path).

- :class:`Occupancy`, for the local controller: a fine grid (``cell`` 0.1 m) whose cells are free when
  their centre is at least ``clearance`` from every wall and box (``BODY_CLEARANCE``: the Go1's half
  length with its head, 0.28 m, plus 5 cm, so the body fits whatever its heading). ``path(a, b)`` is the
  shortest 8-connected path between free cells (A*, no corner cutting), shortened by keeping only the
  points a straight free segment cannot skip; ``nearest_free`` moves a target (a goal 0.2 m from two
  walls, a waypoint beside a box) to the closest place the body fits.
- :func:`blocked_cells` and :func:`blocked_next_states`, for the policy's soft value iteration: cells of
  the policy's grid that overlap a box grown by the body's half width (``BODY_HALF_WIDTH``) are blocked,
  and no move enters one (nor cuts a corner between two blocked neighbours).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from itertools import pairwise
from typing import TYPE_CHECKING

import numpy as np

from stages.common.nav.mdp import MOVES, Grid

if TYPE_CHECKING:
    from stages.validate_go1.mapping import RangeScan

__all__ = ["BODY_CLEARANCE", "BODY_HALF_WIDTH", "Box", "Occupancy", "blocked_cells", "blocked_next_states"]

BODY_CLEARANCE = 0.33  # m, trunk centre to any wall or box
BODY_HALF_WIDTH = 0.15  # m, the Go1's half width over its hips and feet
Box = tuple[float, float, float, float]  # (cx, cy, half_x, half_y)
_STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))


def _box_distance(x: np.ndarray, y: np.ndarray, box: Box) -> np.ndarray:
    cx, cy, hx, hy = box
    dx = np.maximum(np.abs(x - cx) - hx, 0.0)
    dy = np.maximum(np.abs(y - cy) - hy, 0.0)
    return np.hypot(dx, dy)


@dataclass
class Occupancy:
    """The fine free-space map of a room (module doc)."""

    room_size: tuple[float, float]
    obstacles: tuple[Box, ...] = ()
    clearance: float = BODY_CLEARANCE
    cell: float = 0.1
    _free: np.ndarray = field(init=False, repr=False)
    version: int = field(init=False, default=0)  # bumped whenever a scan adds an obstacle

    def __post_init__(self) -> None:
        w, h = self.room_size
        self.nx, self.ny = max(1, round(w / self.cell)), max(1, round(h / self.cell))
        xs = -w / 2 + (np.arange(self.nx) + 0.5) * (w / self.nx)
        ys = -h / 2 + (np.arange(self.ny) + 0.5) * (h / self.ny)
        self._xs, self._ys = xs, ys
        self._inner = (w / 2 - _WALL_MARGIN, h / 2 - _WALL_MARGIN)  # hits beyond are the room's own walls
        gx, gy = np.meshgrid(xs, ys, indexing="xy")  # (ny, nx)
        room = np.minimum(w / 2 - np.abs(gx), h / 2 - np.abs(gy))
        dist = room
        for box in self.obstacles:
            dist = np.minimum(dist, _box_distance(gx, gy, box))
        self._free = dist >= self.clearance
        self._occupied = np.zeros_like(self._free)
        for box in self.obstacles:
            self._occupied |= _box_distance(gx, gy, box) <= self.cell / 2
        self._grown = np.zeros_like(self._free)  # occupied grown by BODY_HALF_WIDTH (sensed cells only)
        self._known = np.zeros_like(self._free)
        self._untraced: list[RangeScan] = []  # scans whose crossed cells are not yet in _known
        self._cached_centres: np.ndarray | None = None
        self._clear_disc = _disc(self.clearance / self.cell)
        self._grow_disc = _disc(BODY_HALF_WIDTH / self.cell + 0.5)
        self._blocked: tuple[int, Grid, np.ndarray] | None = None

    @property
    def _centres(self) -> np.ndarray:
        if self._cached_centres is None:
            iy, ix = np.nonzero(self._free)
            self._cached_centres = np.stack([self._xs[ix], self._ys[iy]], axis=-1)
        return self._cached_centres

    @property
    def has_obstacles(self) -> bool:
        return bool(self.obstacles) or bool(self._grown.any())

    @property
    def known(self) -> np.ndarray:
        """``(ny, nx)`` bool: cells a scan's ray crossed or hit inside the floor."""
        for scan in self._untraced:
            self._trace(scan)
        self._untraced.clear()
        return self._known

    def _trace(self, scan: RangeScan) -> None:
        """Mark the cells ``scan``'s rays crossed (sampled at half a cell) as known."""
        w, h = self.room_size
        ox, oy = scan.origin
        reach = np.where(np.isfinite(scan.ranges), scan.ranges, scan.max_range)
        d = np.arange(0.0, min(scan.max_range, float(reach.max(initial=0.0))), self.cell / 2)[None, :]
        c, s = np.cos(scan.angles)[:, None], np.sin(scan.angles)[:, None]
        px, py = ox + d * c, oy + d * s
        inside = (d < reach[:, None] - self.cell / 2) & (np.abs(px) < w / 2) & (np.abs(py) < h / 2)
        ix, iy = self._cells(px[inside], py[inside])
        self._known[iy, ix] = True

    def add_scan(self, scan: RangeScan) -> None:
        """Mark the cells ``scan``'s rays crossed as known (when :attr:`known` is next read), and every hit
        inside the floor (not on the room's own walls) as known and an obstacle: the body no longer fits
        within ``clearance`` of it."""
        self._untraced.append(scan)
        ox, oy = scan.origin
        hit = np.isfinite(scan.ranges)
        ranges, angles = scan.ranges[hit], scan.angles[hit]
        hx, hy = ox + ranges * np.cos(angles), oy + ranges * np.sin(angles)
        floor = (np.abs(hx) < self._inner[0]) & (np.abs(hy) < self._inner[1])
        if not floor.any():  # every hit is on the room's own walls
            return
        ix, iy = self._cells(hx[floor], hy[floor])
        self._known[iy, ix] = True
        new = ~self._occupied[iy, ix]
        if not new.any():
            return
        cells = set(zip(ix[new].tolist(), iy[new].tolist(), strict=True))
        for jx, jy in cells:
            self._occupied[jy, jx] = True
            _stamp(self._free, jx, jy, self._clear_disc, False)
            _stamp(self._grown, jx, jy, self._grow_disc, True)
        self._cached_centres = None
        self.version += 1

    def _cells(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        w, h = self.room_size
        ix = np.floor((x + w / 2) / (w / self.nx)).astype(np.int64)
        iy = np.floor((y + h / 2) / (h / self.ny)).astype(np.int64)
        # np.clip's wrapper costs several times these two ufuncs on a scan's few points
        return np.minimum(np.maximum(ix, 0), self.nx - 1), np.minimum(np.maximum(iy, 0), self.ny - 1)

    def blocked_cells(self, grid: Grid) -> np.ndarray:
        """``(S,)`` bool: cells of the policy's ``grid`` overlapping an obstacle grown by the body's half
        width: the given boxes (:func:`blocked_cells`) and every sensed one (cached per :attr:`version`)."""
        if self._blocked is not None and self._blocked[0] == self.version and self._blocked[1] is grid:
            return self._blocked[2]
        out = blocked_cells(grid, self.obstacles)
        iy, ix = np.nonzero(self._grown)
        if len(ix):
            out[grid.state_of(np.stack([self._xs[ix], self._ys[iy]], axis=-1))] = True
        self._blocked = (self.version, grid, out)
        return out

    def _cell(self, x: float, y: float) -> tuple[int, int]:
        w, h = self.room_size
        ix = min(self.nx - 1, max(0, math.floor((x + w / 2) / (w / self.nx))))
        iy = min(self.ny - 1, max(0, math.floor((y + h / 2) / (h / self.ny))))
        return ix, iy

    def _centre(self, ix: int, iy: int) -> tuple[float, float]:
        return float(self._xs[ix]), float(self._ys[iy])

    def free(self, x: float, y: float) -> bool:
        """Whether the body fits with its centre at ``(x, y)`` (to the map's resolution)."""
        ix, iy = self._cell(x, y)
        return bool(self._free[iy, ix])

    def free_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:meth:`free` of many points at once (same shape as ``x``)."""
        ix, iy = self._cells(np.ravel(x), np.ravel(y))
        return np.asarray(self._free[iy, ix]).reshape(np.shape(x))

    def occupied_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Whether each point lies in a cell the map holds a wall or box in (same shape as ``x``)."""
        ix, iy = self._cells(np.ravel(x), np.ravel(y))
        return np.asarray(self._occupied[iy, ix]).reshape(np.shape(x))

    def nearest_free(self, x: float, y: float) -> tuple[float, float]:
        """``(x, y)`` itself when free, else the nearest free cell centre (the point itself if none is)."""
        if self.free(x, y) or not len(self._centres):
            return (x, y)
        k = int(np.argmin((self._centres[:, 0] - x) ** 2 + (self._centres[:, 1] - y) ** 2))
        return float(self._centres[k, 0]), float(self._centres[k, 1])

    def segment_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether every point of the segment ``a``-``b`` is free (sampled at half the cell size)."""
        n = max(1, math.ceil(math.dist(a, b) / (self.cell / 2)))
        if n <= _SHORT:  # a few points: floats are cheaper than numpy's calls
            for k in range(n + 1):
                f = k / n
                if not self.free(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])):
                    return False
            return True
        along = np.arange(n + 1) / n  # the same k / n, points and cells as the loop above
        ix, iy = self._cells(a[0] + along * (b[0] - a[0]), a[1] + along * (b[1] - a[1]))
        return bool(self._free[iy, ix].all())

    def path(self, a: tuple[float, float], b: tuple[float, float]) -> list[tuple[float, float]]:
        """Points from ``a`` to ``b`` through free space (module doc); ``[a, b]`` when the segment is free,
        ``[]`` when ``b`` cannot be reached."""
        if self.segment_free(a, b):
            return [a, b]
        start, goal = self._cell(*self.nearest_free(*a)), self._cell(*self.nearest_free(*b))
        cells = self._astar(start, goal)
        if not cells:
            return []
        points = [a, *(self._centre(ix, iy) for ix, iy in cells[1:-1]), b]
        return self._shorten(points)

    def path_length(self, a: tuple[float, float], b: tuple[float, float]) -> float:
        """Length of :meth:`path` (``inf`` when unreachable)."""
        pts = self.path(a, b)
        if not pts:
            return math.inf
        return sum(math.dist(p, q) for p, q in pairwise(pts))

    def _astar(self, start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]]:
        free = self._free
        if not (free[start[1], start[0]] and free[goal[1], goal[0]]):
            return []
        best = {start: 0.0}
        parent: dict[tuple[int, int], tuple[int, int]] = {}
        todo = [(math.dist(start, goal), 0.0, start)]
        while todo:
            _, g, node = heapq.heappop(todo)
            if node == goal:
                out = [node]
                while out[-1] in parent:
                    out.append(parent[out[-1]])
                return out[::-1]
            if g > best.get(node, math.inf):
                continue
            for dx, dy in _STEPS:
                nx_, ny_ = node[0] + dx, node[1] + dy
                if not (0 <= nx_ < self.nx and 0 <= ny_ < self.ny) or not free[ny_, nx_]:
                    continue
                if dx and dy and not (free[node[1], nx_] and free[ny_, node[0]]):
                    continue  # no corner cutting
                cost = g + (1.4142135623730951 if dx and dy else 1.0)
                if cost < best.get((nx_, ny_), math.inf):
                    best[(nx_, ny_)] = cost
                    parent[(nx_, ny_)] = node
                    heapq.heappush(todo, (cost + math.dist((nx_, ny_), goal), cost, (nx_, ny_)))
        return []

    def _shorten(self, points: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out = [points[0]]
        i = 0
        while i < len(points) - 1:
            j = len(points) - 1
            while j > i + 1 and not self.segment_free(points[i], points[j]):
                j -= 1
            out.append(points[j])
            i = j
        return out


_WALL_MARGIN = 0.05  # m: hits this close to the floor's edge are the room's own walls
_SHORT = 12  # samples up to which segment_free loops over floats


def _disc(radius: float) -> np.ndarray:
    """``(K, 2)`` integer offsets within ``radius`` cells of a cell."""
    r = math.ceil(radius)
    dx, dy = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1), indexing="xy")
    keep = np.hypot(dx, dy) <= radius
    return np.stack([dx[keep], dy[keep]], axis=-1)


def _stamp(grid: np.ndarray, ix: int, iy: int, disc: np.ndarray, value: bool) -> None:
    x, y = disc[:, 0] + ix, disc[:, 1] + iy
    ok = (x >= 0) & (x < grid.shape[1]) & (y >= 0) & (y < grid.shape[0])
    grid[y[ok], x[ok]] = value


def blocked_cells(grid: Grid, obstacles: tuple[Box, ...], half_width: float = BODY_HALF_WIDTH) -> np.ndarray:
    """``(S,)`` bool: cells of ``grid`` overlapping a box grown by ``half_width`` on every side."""
    c = grid.centres()
    hw, hh = grid.room_size_xy[0] / grid.nx / 2, grid.room_size_xy[1] / grid.ny / 2
    out = np.zeros(grid.n_states, dtype=bool)
    for cx, cy, bx, by in obstacles:
        out |= (np.abs(c[:, 0] - cx) < bx + half_width + hw) & (np.abs(c[:, 1] - cy) < by + half_width + hh)
    return out


def blocked_next_states(grid: Grid, blocked: np.ndarray) -> np.ndarray:
    """``grid.next_states()`` with every move into a blocked cell, or diagonally past one, set to ``-1``."""
    nxt = grid.next_states().copy()
    if not blocked.any():
        return nxt
    iy, ix = np.divmod(np.arange(grid.n_states), grid.nx)
    for a, (dx, dy) in enumerate(MOVES):
        ok = nxt[:, a] >= 0
        into = np.zeros_like(ok)
        into[ok] = blocked[nxt[ok, a]]
        if dx and dy:
            side_x = np.where(
                (ix + dx >= 0) & (ix + dx < grid.nx), iy * grid.nx + np.clip(ix + dx, 0, grid.nx - 1), -1
            )
            side_y = np.where(
                (iy + dy >= 0) & (iy + dy < grid.ny), np.clip(iy + dy, 0, grid.ny - 1) * grid.nx + ix, -1
            )
            into |= ok & (
                (side_x >= 0) & blocked[np.maximum(side_x, 0)]
                | (side_y >= 0) & blocked[np.maximum(side_y, 0)]
            )
        nxt[into, a] = -1
    return nxt
