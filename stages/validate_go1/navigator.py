"""From light readings to velocity commands: the robot's cue, its target, a route there, and arrival.

Every decision tick (10 Hz) the :class:`Navigator`

1. adds a visible reading's light estimate to its track and computes its cue with the ONE observation
   model the policy was trained with (``stages.common.nav.cue``: ``observe`` then ``cue_at``: the latest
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

from stages.common.nav.cue import CueSpec, CueTrack, cue_at, observe
from stages.validate_go1.gait import Twist
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.steering import CommandShaper, FollowParams, RouteFollower, pursue

__all__ = ["LightMemory", "Mode", "Navigator", "Planner", "Rule", "Search"]

Point = tuple[float, float]
Rule = Literal["chase", "running_mean", "circle_fit", "oracle", "policy"]
_CUE_POINT: dict[str, str] = {
    "chase": "latest",
    "running_mean": "mean",
    "circle_fit": "centre",
    "policy": "centre",
}


class Mode(StrEnum):
    """What a controller is doing (recorded with every command)."""

    SEARCH = "search"
    FOLLOW = "follow"
    APPROACH = "approach"
    ARRIVED = "arrived"
    RANDOM = "random"


class Planner(Protocol):
    """What the navigator needs of a policy: its cue settings, and waypoints from a start given the cue."""

    @property
    def cue_spec(self) -> CueSpec: ...

    def plan(self, start_xy: np.ndarray, cue: CueTrack) -> np.ndarray: ...


@dataclass
class LightMemory:
    """The light sightings so far, and the cue they give (``stages.common.nav.cue``, with ``spec``)."""

    spec: CueSpec = field(default_factory=CueSpec)
    t: list[float] = field(default_factory=list)
    xy: list[Point] = field(default_factory=list)
    _cue: CueTrack | None = None
    _cue_t: float = -1.0

    def add(self, t: float, reading: LightReading) -> None:
        if reading.visible:
            self.t.append(t)
            self.xy.append(reading.estimate)
            self._cue = None

    @property
    def seen(self) -> bool:
        return bool(self.t)

    def cue(self, t: float) -> CueTrack:
        """The cue at ``t`` (one row), recomputed only after a new sighting."""
        if self._cue is None or self._cue_t != t:
            track = observe(np.asarray(self.t), np.asarray(self.xy).reshape(-1, 2))
            self._cue, self._cue_t = cue_at(track, t, self.spec), t
        return self._cue


@dataclass
class Search:
    """Until the light is seen: dwell ``dwell_s`` turning at each viewpoint, then walk to the next.

    Viewpoints are the room's centre and its four quadrant centres, each moved to where the body fits,
    those unreachable from the start dropped, and visited in a greedy nearest-by-path order from the
    start (cycling)."""

    occupancy: Occupancy
    start: Point
    params: FollowParams = field(default_factory=FollowParams)
    dwell_s: float = 3.0
    turn: float = 0.6  # rad/s while dwelling

    def __post_init__(self) -> None:
        w, h = self.occupancy.room_size
        spots = [(0.0, 0.0), (w / 4, h / 4), (-w / 4, h / 4), (-w / 4, -h / 4), (w / 4, -h / 4)]
        free = [self.occupancy.nearest_free(*s) for s in spots]
        reachable = [s for s in free if math.isfinite(self.occupancy.path_length(self.start, s))]
        order: list[Point] = []
        here = self.start
        while reachable:
            nxt = min(reachable, key=lambda s: self.occupancy.path_length(here, s))
            reachable.remove(nxt)
            order.append(nxt)
            here = nxt
        self.viewpoints = order
        self._dwelt = 0.0
        self._follower = RouteFollower(self.occupancy, self.params)
        self._heading_to: Point | None = None

    def step(self, x: float, y: float, yaw: float) -> Twist:
        if self._dwelt < self.dwell_s or not self.viewpoints:
            self._dwelt += self.params.decide_dt
            return (0.0, 0.0, self.turn)
        target = self.viewpoints[0]
        if math.dist((x, y), target) < 0.3:
            self.viewpoints.append(self.viewpoints.pop(0))
            self._dwelt, self._heading_to = 0.0, None
            return (0.0, 0.0, self.turn)
        if self._heading_to != target:
            self._follower.set_route(self.occupancy.path((x, y), target) or [target])
            self._heading_to = target
        return self._follower.step(x, y, yaw, final=True)


@dataclass
class Navigator:
    """Cue-driven navigation by one of the rules (module doc)."""

    occupancy: Occupancy
    start: Point
    rule: Rule
    planner: Planner | None = None
    goal: Point | None = None  # the oracle's
    params: FollowParams = field(default_factory=FollowParams)
    replan_distance: float = 0.5  # m
    replan_far: float = 1.5  # m
    replan_every: float = 1.0  # m
    mode: Mode = Mode.SEARCH
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        if (self.rule == "policy") != (self.planner is not None) or (self.rule == "oracle") != (
            self.goal is not None
        ):
            raise ValueError(
                f"navigator: rule {self.rule!r} needs a planner only for 'policy', a goal only for 'oracle'"
            )
        self.memory = LightMemory(self.planner.cue_spec if self.planner is not None else CueSpec())
        self.search = Search(self.occupancy, self.start, self.params)
        self.follower = RouteFollower(self.occupancy, self.params)
        self.shaper = CommandShaper(self.params)
        self._target: Point | None = None
        self._routed_to: Point | None = None
        self._planned_for: Point | None = None
        self._planned_at: Point = (math.inf, math.inf)
        self._on_plan = False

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
            self._maybe_plan(x, y, raw, cue)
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

    def _maybe_plan(self, x: float, y: float, point: Point, cue: CueTrack) -> None:
        moved = self._planned_for is None or math.dist(point, self._planned_for) > self.replan_distance
        retry = (
            not self._on_plan
            and math.dist((x, y), point) > self.replan_far
            and math.dist((x, y), self._planned_at) > self.replan_every
        )
        if not (moved or retry):
            return
        assert self.planner is not None
        cells = np.asarray(self.planner.plan(np.array([x, y]), cue), dtype=float).reshape(-1, 2)
        waypoints = [self.occupancy.nearest_free(float(cx), float(cy)) for cx, cy in cells[1:]]
        self.plans.append(np.asarray([(x, y), *waypoints], dtype=float))
        self._planned_for, self._planned_at = point, (x, y)
        route: list[Point] = [(x, y)]
        for wp in waypoints:
            leg = self.occupancy.path(route[-1], wp)
            route.extend(leg[1:] if leg else [wp])
        self.follower.set_route(route[1:])
        self._on_plan = len(route) > 1
        self._routed_to = None
