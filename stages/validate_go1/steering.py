"""Steering: pure pursuit along a route through free space, and the shaping of the commands it gives.

:func:`pursue` is the steering law towards one point: heading error ``e``, ``yaw_rate = clip(k_w e)``,
``vx = cruise * max(0, cos e)^2`` (zero while ``|e| > turn_in_place``), and on the final stretch
``vx <= k_v * distance``; a last point within ``step_within`` and more than ``turn_in_place`` off the heading
is stepped to without turning (at ``min(step_speed, k_v * distance)``, backwards and sideways in the trunk's
frame) when the body there has ``step_margin`` more room behind it than the map's clearance (its rear knees
reach past it): turning in place beside the end of a wall can pin the body against it.

:class:`RouteFollower` walks a polyline (a policy's waypoints or a path from
:class:`~stages.validate_go1.occupancy.Occupancy`): it drops the points the robot has passed (within
``reach``, and those before the nearest of the next ``window`` when that one is within ``lookahead``)
and aims at the first point beyond
``lookahead`` (pure pursuit), or at the last one before it when the straight way there is not free.

:class:`CommandShaper` smooths what reaches the gait: the yaw rate is capped at ``max_turn``, each
component is low-passed (``alpha``) and rate-limited (``max_accel`` per second), and the forward speed is
cut while turning hard, ``vx <= cruise * (1 - 0.5 |wz| / max_turn)``, so a plan's turns never ask the
trot for more than it holds on a slippery floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from stages.validate_go1.gait import Twist
from stages.validate_go1.occupancy import Occupancy

__all__ = ["CommandShaper", "FollowParams", "RouteFollower", "pursue", "wrap"]

Point = tuple[float, float]


@dataclass(frozen=True)
class FollowParams:
    """Steering settings (SI units)."""

    cruise: float = 0.5  # m/s
    turn_gain: float = 1.5  # 1/s
    max_turn: float = 0.8  # rad/s
    turn_in_place: float = 1.0  # rad: larger heading errors stop forward motion
    lookahead: float = 0.8  # m
    reach: float = 0.35  # m: a route point this close is passed
    speed_gain: float = 0.8  # 1/s, close-in slow-down
    step_within: float = 0.8  # m: a last point this close and behind is stepped to, without turning
    step_speed: float = 0.2  # m/s: that step's speed (the trot's measured backward and sideways speed)
    step_margin: float = 0.1  # m: free space needed behind the body at such a point (the rear knees' reach)
    arrive: float = 0.08  # m: at the target, the robot stops and declares arrival
    rearm: float = 0.35  # m: an arrived robot walks again when its target moves this far from it
    max_accel: tuple[float, float] = (0.5, 1.5)  # forward m/s^2, yaw rad/s^2
    alpha: float = 0.5  # low-pass weight of the new command per decision tick
    decide_dt: float = 0.1  # s between decisions


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def pursue(
    x: float, y: float, yaw: float, target: Point, p: FollowParams, *, final: bool, may_step: bool = True
) -> Twist:
    """Velocity command steering the robot at ``(x, y, yaw)`` towards ``target`` (see module doc)."""
    dx, dy = target[0] - x, target[1] - y
    dist = math.hypot(dx, dy)
    err = wrap(math.atan2(dy, dx) - yaw)
    wz = max(-p.max_turn, min(p.max_turn, p.turn_gain * err))
    vx = 0.0 if abs(err) > p.turn_in_place else p.cruise * max(0.0, math.cos(err)) ** 2
    if final:
        vx = min(vx, p.speed_gain * dist)
        if dist < 0.05:
            return (0.0, 0.0, 0.0)
        if may_step and dist < p.step_within and abs(err) > p.turn_in_place:  # close, behind: step
            v = min(p.step_speed, p.speed_gain * dist) / dist
            c, s = math.cos(yaw), math.sin(yaw)
            return (v * (c * dx + s * dy), v * (c * dy - s * dx), 0.0)
    return (vx, 0.0, wz)


@dataclass
class RouteFollower:
    """Pure pursuit along a polyline through free space (module doc)."""

    occupancy: Occupancy
    params: FollowParams = field(default_factory=FollowParams)
    route: list[Point] = field(default_factory=list)
    window: int = 6  # route points searched for the nearest

    def set_route(self, points: list[Point]) -> None:
        self.route = list(points)

    @property
    def done(self) -> bool:
        return not self.route

    def step(self, x: float, y: float, yaw: float, *, final: bool) -> Twist:
        """The command towards the route's next point; ``final``: slow down on the last one."""
        p, route = self.params, self.route
        if len(route) > 1:  # from the nearest of the next points within the lookahead: a point cut past
            window = route[: self.window]  # is passed (a far later point, round a wall, is not)
            near = min(range(len(window)), key=lambda i: math.dist((x, y), window[i]))
            if math.dist((x, y), window[near]) < p.lookahead:
                del route[:near]
        while route and (len(route) > 1 or not final) and math.dist((x, y), route[0]) < p.reach:
            route.pop(0)
        if not route:
            return (0.0, 0.0, 0.0)
        k = 0  # the first point beyond the lookahead, if the way there is free; else the last free one before
        while k + 1 < len(route) and math.dist((x, y), route[k]) < p.lookahead:
            if not self.occupancy.segment_free((x, y), route[k + 1]):
                break
            k += 1
        last = final and k == len(route) - 1
        may_step = last and self._rear_fits(route[k], yaw)
        return pursue(x, y, yaw, route[k], p, final=last, may_step=may_step)

    def _rear_fits(self, target: Point, yaw: float) -> bool:
        """Whether the body, stepped to ``target`` with its heading ``yaw`` kept, has ``step_margin`` more
        room behind it than the map's clearance: its rear knees reach 0.36 m behind the trunk centre, past
        the map's 0.33 m (the map's clearance is for a robot that turns to face where it walks)."""
        m = self.params.step_margin
        return self.occupancy.free(target[0] - m * math.cos(yaw), target[1] - m * math.sin(yaw))


@dataclass
class CommandShaper:
    """Low-pass, rate limits and turn-speed coupling of the commands (module doc)."""

    params: FollowParams = field(default_factory=FollowParams)
    current: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def __call__(self, want: Twist) -> Twist:
        p, cur = self.params, self.current
        wz = max(-p.max_turn, min(p.max_turn, want[2]))
        vx = min(want[0], p.cruise * (1.0 - 0.5 * abs(wz) / p.max_turn))
        limits = (p.max_accel[0], p.max_accel[0], p.max_accel[1])
        for k, target in enumerate((vx, want[1], wz)):
            smooth = cur[k] + p.alpha * (target - cur[k])
            step = limits[k] * p.decide_dt
            cur[k] += max(-step, min(step, smooth - cur[k]))
        if want == (0.0, 0.0, 0.0) and max(abs(c) for c in cur) < 0.02:
            cur[:] = [0.0, 0.0, 0.0]  # a stop is a stop: the gait settles with all feet down
        return (cur[0], cur[1], cur[2])
