"""From light readings to velocity commands: the robot's cue, its target, a route there, and arrival.

Every decision tick (10 Hz) the :class:`Navigator`

1. adds a visible reading's light estimate to its track and computes its cue with the ONE observation
   model the policy was trained with (``stages.common.nav.belief``: ``observe`` then ``cue_at``: the latest
   sighting, the running mean, the least-squares circle centre, seen time, spread, fit flag);
2. with nothing seen yet, searches (:class:`Search`);
3. picks its target by its ``rule``: ``chase`` the latest sighting, ``running_mean`` the mean of the
   sightings, ``circle_fit`` the circle centre, ``oracle`` the true goal (it is told), ``policy`` the
   circle centre as well, reached along the policy's plan; the target is moved to the nearest place the
   body fits (:class:`~stages.validate_go1.occupancy.Occupancy`);
4. with a planner (the policy), plans when it has no plan or its cue point moved more than
   ``replan_distance`` since the last plan, and, while closing in from farther than ``replan_far``, every
   ``replan_every`` metres walked; the plan's cells (a soft value iteration on the policy's grid, obstacles
   blocked) become a route through free space (``Mode.FOLLOW``). After the plan's last cell a local
   controller closes in on the target (``Mode.APPROACH``; the share of the path it walks is reported as
   ``approach_fraction``). Without a planner the route is the shortest free path to the target;
5. stops and declares arrival (``Mode.ARRIVED``) within ``arrive`` of the target, and walks again only
   when the target moves ``rearm`` away;
6. shapes the command (:class:`~stages.validate_go1.steering.CommandShaper`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Literal, Protocol

import numpy as np

from stages.common.nav.belief import CueSpec, CueTrack
from stages.common.nav.mdp import Grid
from stages.common.nav.observation import Sightings
from stages.validate_go1.gait import Twist
from stages.validate_go1.mapping import RangeScan
from stages.validate_go1.observations import Observations
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.planning import Decision
from stages.validate_go1.search import Search
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.steering import CommandShaper, FollowParams, RouteFollower, pursue

__all__ = [
    "Decider",
    "LightMemory",
    "Mode",
    "Navigator",
    "Planner",
    "PolicyNavigator",
    "Rule",
    "Search",
    "exit_point",
    "route_through",
]

Point = tuple[float, float]
Rule = Literal["chase", "running_mean", "circle_fit", "oracle", "policy+approach"]
_CUE_POINT: dict[str, str] = {
    "chase": "latest",
    "running_mean": "mean",
    "circle_fit": "centre",
    "policy+approach": "centre",  # the hybrid baseline's hand-written final approach
}


class Mode(StrEnum):
    """What a controller is doing (recorded with every command)."""

    SEARCH = "search"
    FOLLOW = "follow"
    APPROACH = "approach"
    ARRIVED = "arrived"
    RANDOM = "random"


class Planner(Protocol):
    """What the hybrid navigator needs of a policy: its cue settings, its grid, the blocked cells, and
    waypoints from a start given the cue."""

    @property
    def cue_spec(self) -> CueSpec: ...

    @property
    def grid(self) -> Grid: ...

    def set_blocked(self, blocked: np.ndarray) -> None: ...

    def plan(self, start_xy: np.ndarray, seen: LightMemory, now: float) -> np.ndarray: ...


class Decider(Planner, Protocol):
    """What the policy navigator needs: the learned decision at a cell (contract C), the snapped cue
    state its decision depends on, and its cell size."""

    @property
    def cell_size(self) -> float: ...

    def state_key(self, seen: LightMemory, now: float) -> tuple[int, ...]: ...

    def decide(self, xy: np.ndarray, seen: LightMemory, now: float) -> Decision: ...

    def exit_mass(
        self, seen: LightMemory, now: float, waypoints: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass
class LightMemory:
    """The light sightings so far, and the cue they give (``stages.common.nav.belief``, with ``spec``), or the
    observation stream (contract B's :class:`~stages.common.nav.observation.Sightings`: every tick, the light
    in view with where it was seen, or out of view; an out-of-view tick's position is never read)."""

    spec: CueSpec = field(default_factory=CueSpec)
    t: list[float] = field(default_factory=list)
    xy: list[Point] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._observed = Observations(self.spec)  # the cue, updated per sighting in O(1) (H3b)
        self._fed = 0  # sightings added to _observed so far: they are added when the cue is next read
        self._ticks: tuple[list[float], list[Point], list[bool]] = ([], [], [])  # every tick: t, xy, in view

    def add(self, t: float, reading: LightReading) -> None:
        if reading.visible:
            self.t.append(t)
            self.xy.append(reading.estimate)
        self._ticks[0].append(t)
        self._ticks[1].append(reading.estimate if reading.visible else (0.0, 0.0))
        self._ticks[2].append(reading.visible)

    @property
    def seen(self) -> bool:
        return bool(self.t)

    def cue(self, t: float) -> CueTrack:
        """The cue at ``t`` (one row): ``cue_at`` of every sighting, from running sums (no refit), each
        sighting added to them once, in order, when the cue is first read after it (a sightings policy
        never reads it)."""
        for k in range(self._fed, len(self.t)):
            self._observed.add(self.t[k], *self.xy[k])
        self._fed = len(self.t)
        return self._observed.cue(t)

    def sightings(self) -> Sightings:
        """Every tick so far as the observation stream (one light: fly 0; checked by ``Sightings``: times
        finite and sorted, positions finite)."""
        t, xy, in_view = self._ticks
        n = len(t)
        return Sightings(
            np.array(t, dtype=np.float64),
            np.array(xy, dtype=np.float64).reshape(n, 2),
            np.zeros(n, dtype=np.int64),
            np.array(in_view, dtype=bool),
        )


@dataclass
class Navigator:
    """Cue-driven navigation by one of the hand-written rules (module doc); ``policy+approach`` walks the
    policy's plan, then closes in on the circle centre by hand."""

    occupancy: Occupancy
    start: Point
    rule: Rule
    planner: Planner | None = None
    goal: Point | None = None  # the oracle's
    params: FollowParams = field(default_factory=FollowParams)
    view: tuple[float, float] = (math.radians(55.0), 20.0)  # the light sensor's half angle (rad), range (m)
    replan_distance: float = 0.5  # m
    replan_far: float = 1.5  # m
    replan_every: float = 1.0  # m
    mode: Mode = Mode.SEARCH
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        if (self.rule == "policy+approach") != (self.planner is not None) or (self.rule == "oracle") != (
            self.goal is not None
        ):
            raise ValueError(
                f"navigator: rule {self.rule!r} needs a planner only for 'policy+approach', a goal only for"
                " 'oracle'"
            )
        self.memory = LightMemory(self.planner.cue_spec if self.planner is not None else CueSpec())
        self.search = Search(self.occupancy, self.start, self.params, *self.view)
        self.follower = RouteFollower(self.occupancy, self.params)
        self.shaper = CommandShaper(self.params)
        self._target: Point | None = None
        self._routed_to: Point | None = None
        self._planned_for: Point | None = None
        self._planned_at: Point = (math.inf, math.inf)
        self._on_plan = False
        self._version = self.occupancy.version

    def see(self, scan: RangeScan) -> None:
        """Add a range scan to the map (walls and boxes are known only from these) and the light sensor's
        view from it to the search's looked map."""
        self.occupancy.add_scan(scan)
        self.search.see(scan)

    def _cue_target(self, t: float) -> tuple[Point | None, CueTrack | None]:
        if self.goal is not None:
            return self.goal, None
        if not self.memory.seen:
            return None, None
        cue = self.memory.cue(t)
        point = cue.point(_CUE_POINT[self.rule])[0]
        return (float(point[0]), float(point[1])), cue

    def command(self, t: float, x: float, y: float, yaw: float, reading: LightReading) -> Twist:
        """The velocity command for the robot at ``(x, y, yaw)`` at time ``t`` given this tick's reading."""
        self.memory.add(t, reading)
        if self.occupancy.version != self._version:  # the map changed: route (and plan) again
            self._version, self._routed_to, self._planned_for = self.occupancy.version, None, None
        raw, cue = self._cue_target(t)
        if raw is None:
            self.mode = Mode.SEARCH
            return self.shaper(self.search.step(x, y, yaw))
        target = self.occupancy.nearest_free(*raw)
        self._target = target
        d = math.dist((x, y), target)
        if self.mode == Mode.ARRIVED and d < self.params.rearm:
            return self.shaper((0.0, 0.0, 0.0))
        if d < self.params.arrive:
            self.mode = Mode.ARRIVED
            self._routed_to = None
            return self.shaper((0.0, 0.0, 0.0))
        if self.planner is not None and cue is not None:
            self._maybe_plan(x, y, raw, t)
        if not self._on_plan:
            self._route_to(x, y, target)
        twist = self.follower.step(x, y, yaw, final=not self._on_plan)
        if self._on_plan and self.follower.done:
            self._on_plan, self._routed_to = False, None
        self.mode = Mode.FOLLOW if self._on_plan else Mode.APPROACH
        return self.shaper(
            twist if self.follower.route else pursue(x, y, yaw, target, self.params, final=True)
        )

    def _route_to(self, x: float, y: float, target: Point) -> None:
        """Straight at the target when the way is free (every tick: the target moves with the cue), else
        the shortest free path, recomputed when the target moved more than 0.1 m."""
        if self.occupancy.segment_free((x, y), target):
            self.follower.set_route([target])
            self._routed_to = None
        elif self._routed_to is None or math.dist(self._routed_to, target) > 0.1:
            self.follower.set_route(self.occupancy.path((x, y), target) or [target])
            self._routed_to = target
        elif self.follower.route:
            self.follower.route[-1] = target

    def _maybe_plan(self, x: float, y: float, point: Point, t: float) -> None:
        moved = self._planned_for is None or math.dist(point, self._planned_for) > self.replan_distance
        retry = (
            not self._on_plan
            and math.dist((x, y), point) > self.replan_far
            and math.dist((x, y), self._planned_at) > self.replan_every
        )
        if not (moved or retry):
            return
        assert self.planner is not None
        self.planner.set_blocked(self.occupancy.blocked_cells(self.planner.grid))
        cells = np.asarray(self.planner.plan(np.array([x, y]), self.memory, t), dtype=float).reshape(-1, 2)
        self.plans.append(np.asarray([(x, y), *cells[1:]], dtype=float))
        self._planned_for, self._planned_at = point, (x, y)
        route = route_through(self.occupancy, (x, y), cells[1:])
        self.follower.set_route(route[1:])
        self._on_plan = len(route) > 1
        self._routed_to = None


def route_through(occupancy: Occupancy, start: Point, cells: np.ndarray) -> list[Point]:
    """From ``start`` along the plan's ``cells`` (each moved to where the body fits), any-angle: from each
    point of the route straight to the farthest later cell a free segment reaches (line of sight on the
    robot's own map with the body's clearance, so it never passes closer than ``clearance`` to a sensed
    wall or box); where no later cell is in sight, the shortest free path to the next one (round the
    obstacle). Where the plan's 8-connected cells staircase through free space, the body walks straight.
    The cells, and so where the plan goes and ends, stay the learned policy's."""
    points = [occupancy.nearest_free(float(cx), float(cy)) for cx, cy in np.asarray(cells).reshape(-1, 2)]
    route: list[Point] = [start]
    i = 0
    while i < len(points):
        here = route[-1]
        j = next((k for k in range(len(points) - 1, i - 1, -1) if _in_sight(occupancy, here, points[k])), -1)
        if j < 0:
            leg = occupancy.path(here, points[i])
            route.extend(leg[1:] if leg else [points[i]])
            j = i
        else:
            route.append(points[j])
        i = j + 1
    return route


def _in_sight(occupancy: Occupancy, a: Point, b: Point) -> bool:
    """:meth:`Occupancy.segment_free` at once: every point of ``a``-``b`` sampled at half the map's cell."""
    n = max(1, math.ceil(math.dist(a, b) / (occupancy.cell / 2)))
    f = np.linspace(0.0, 1.0, n + 1)
    return bool(occupancy.free_at(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])).all())


def exit_point(cells: np.ndarray, mass: np.ndarray) -> Point:
    """The ``mass``-weighted mean of ``cells`` (``(K, 2)``, the exit cell and its neighbours): where the
    learned policy's exit probability mass lies, finer than its cells (the weights are the learned soft
    policy's, :meth:`Decider.exit_mass`; the weighted mean is the only hand-written step)."""
    w = np.clip(np.asarray(mass, dtype=float), 0.0, None)
    c = np.asarray(cells, dtype=float).reshape(-1, 2)
    if not len(c):
        raise ValueError("exit_point: no cells")
    if w.shape != (len(c),) or not np.isfinite(w).all() or w.sum() <= 0.0:
        return float(c[0, 0]), float(c[0, 1])  # no mass to weigh by: the exit cell's centre
    x, y = (w[:, None] * c).sum(axis=0) / w.sum()
    return float(x), float(y)


@dataclass
class PolicyNavigator:
    """The learned policy decides where to go and when to stop; hand-written code only moves the body.

    With nothing seen it searches (:class:`Search`). Once the light has been seen it asks the policy
    (:meth:`Decider.decide`, contract C) for its decision at the robot's cell, from the cue now, on the
    blocked cells of the robot's range map: when the cue's snapped state or the map changes, and every
    ``replan_every`` metres walked. It walks the decision's cells any-angle (:func:`route_through`: straight
    to the farthest later cell in sight, round obstacles; ``Mode.FOLLOW``) and stops (``Mode.ARRIVED``)
    where the learned policy exits: in the plan's exit cell, at the point its exit probability mass gives
    (:meth:`Decider.exit_mass`: the probability that the learned soft policy, from the decision's cell,
    exits at the exit cell and at each of its neighbours, weighted by :func:`exit_point`; asked once the
    robot is within ``refine_within`` of the exit cell, the cell's centre until then), within
    ``params.arrive`` of it; at once when the decision at its own cell is ``stop`` (then it first steps to
    that point). Stopped, it walks again only when a new decision's exit
    cell is more than one cell away."""

    occupancy: Occupancy
    start: Point
    decider: Decider
    params: FollowParams = field(default_factory=FollowParams)
    view: tuple[float, float] = (math.radians(55.0), 20.0)  # the light sensor's half angle (rad), range (m)
    replan_every: float = 1.0  # m
    refine_within: float = 1.5  # m from the exit cell: where the stop point is asked of the policy
    mode: Mode = Mode.SEARCH
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.memory = LightMemory(self.decider.cue_spec)
        self.search = Search(self.occupancy, self.start, self.params, *self.view)
        self.follower = RouteFollower(self.occupancy, self.params)
        self.shaper = CommandShaper(self.params)
        self._key: tuple[object, ...] | None = None
        self._decided_at: Point = (math.inf, math.inf)
        self._exit: Point | None = None  # where it stops: the exit cell's centre, then its stop point
        self._exit_cell: Point | None = None
        self._cells = np.zeros((0, 2))
        self._refined = False
        self.decisions = 0
        self.last_decision: tuple[float, Point, Decision] | None = None

    def see(self, scan: RangeScan) -> None:
        """Add a range scan to the map (walls and boxes are known only from these) and the light sensor's
        view from it to the search's looked map."""
        self.occupancy.add_scan(scan)
        self.search.see(scan)

    def command(self, t: float, x: float, y: float, yaw: float, reading: LightReading) -> Twist:
        """The velocity command for the robot at ``(x, y, yaw)`` at time ``t`` given this tick's reading."""
        self.memory.add(t, reading)
        if not self.memory.seen:
            self.mode = Mode.SEARCH
            return self.shaper(self.search.step(x, y, yaw))
        key = (*self.decider.state_key(self.memory, t), self.occupancy.version)
        walked = math.dist((x, y), self._decided_at) > self.replan_every and self.mode is not Mode.ARRIVED
        if key != self._key or walked or self._exit is None:
            self._decide(x, y, t)
            self._key = key
        elif self.mode is not Mode.ARRIVED:
            self._refine(x, y, t)
        assert self._exit is not None
        d = math.dist((x, y), self._exit)
        if self.mode is Mode.ARRIVED or d < self.params.arrive:
            self.mode = Mode.ARRIVED
            return self.shaper((0.0, 0.0, 0.0))
        self.mode = Mode.FOLLOW
        if self.follower.done:
            self.follower.set_route([self._exit])
        return self.shaper(self.follower.step(x, y, yaw, final=True))

    def _decide(self, x: float, y: float, t: float) -> None:
        self.decider.set_blocked(self.occupancy.blocked_cells(self.decider.grid))
        decision = self.decider.decide(np.array([x, y]), self.memory, t)
        self.decisions += 1
        self.last_decision = (t, (x, y), decision)
        cells = np.asarray(decision.waypoints, dtype=float).reshape(-1, 2)
        self.plans.append(np.asarray([(x, y), *cells[1:]], dtype=float))
        self._decided_at = (x, y)
        exit_cell = self.occupancy.nearest_free(float(cells[-1, 0]), float(cells[-1, 1]))
        moved = self._exit_cell is None or math.dist(exit_cell, self._exit_cell) > self.decider.cell_size
        if self.mode is Mode.ARRIVED and not moved:
            return  # stopped where the policy still exits
        self._exit_cell, self._exit, self._cells, self._refined = exit_cell, exit_cell, cells, False
        self.mode = Mode.FOLLOW if self.mode is Mode.ARRIVED else self.mode
        if not self._refine(x, y, t):
            self._route(x, y)

    def _refine(self, x: float, y: float, t: float) -> bool:
        """Within ``refine_within`` of the exit cell, once per decision: stop at the point the learned
        policy's exit probability mass gives (and route there); whether it did."""
        if (
            self._refined
            or self._exit_cell is None
            or math.dist((x, y), self._exit_cell) > self.refine_within
        ):
            return False
        cells, mass = self.decider.exit_mass(self.memory, t, self._cells)
        point = exit_point(cells, mass)
        self._exit, self._refined = self.occupancy.nearest_free(*point), True
        self._route(x, y)
        return True

    def _route(self, x: float, y: float) -> None:
        assert self._exit is not None
        route = route_through(self.occupancy, (x, y), np.vstack([self._cells[1:-1], [self._exit]]))
        self.follower.set_route(route[1:])
