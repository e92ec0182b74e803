"""From light readings to velocity commands: the policy's plan as waypoints, then a close-in on the light.

At every decision tick (10 Hz) the navigator

1. folds a visible reading into its estimate of the stimulus (the light) position, an exponential mean
   ``s <- s + alpha (z - s)`` (the first reading initialises it);
2. with no estimate yet, searches: a full turn in place, then walks to the next viewpoint (the room's
   centre, then its four quadrant centres) and turns there, so a light hidden behind an obstacle from the
   start is still found;
3. plans with the policy when it has no plan, or the estimate moved more than ``replan_distance`` since the
   last plan: ``policy.plan(room, here, s)`` returns the cells the learned (soft value iteration) policy
   visits until it exits, and those cell centres become waypoints (kept ``wall_margin`` from the walls);
4. follows the waypoints by pure pursuit: the target is the first waypoint beyond ``lookahead`` from the
   robot, counting from the nearest remaining one;
5. after the last waypoint, closes in on the estimated light with the same pursuit law, slowing down as
   ``v = min(cruise, k_v * distance)``. This last part is a local controller, not the policy: the time and
   path spent in it are reported apart (``approach_fraction``). While closing in from farther than
   ``replan_far``, the policy is asked again every ``replan_every`` metres walked (a policy may exit early
   from some cells and go on from others).

:func:`pursue` is the steering law: heading error ``e``, ``yaw_rate = clip(k_w e)``,
``vx = cruise * max(0, cos e)^2`` (zero while ``|e| > turn_in_place``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from stages.validate_go1.gait import Twist
from stages.validate_go1.sensing import LightReading

__all__ = ["FollowParams", "Navigator", "Planner", "pursue"]


class Planner(Protocol):
    """What the navigator needs of a policy (``stages.common.nav.policy.Policy`` satisfies it)."""

    def plan(
        self,
        room_size_xy: tuple[float, float],
        start_xy: np.ndarray,
        stimulus_xy: np.ndarray,
        *,
        temperature: float = 0.0,
        rng: np.random.Generator | None = None,
        max_steps: int | None = None,
    ) -> np.ndarray: ...


@dataclass(frozen=True)
class FollowParams:
    """Steering settings (SI units)."""

    cruise: float = 0.5  # m/s
    turn_gain: float = 1.5  # 1/s
    max_turn: float = 1.0  # rad/s
    turn_in_place: float = 1.0  # rad: larger heading errors stop forward motion
    lookahead: float = 0.6  # m
    speed_gain: float = 0.8  # 1/s, close-in slow-down
    alpha: float = 0.2  # estimate smoothing
    replan_distance: float = 0.5  # m
    replan_far: float = 1.5  # m
    replan_every: float = 1.0  # m
    wall_margin: float = 0.45  # m, waypoints and targets stay this far inside the walls
    search_turn: float = 0.6  # rad/s while nothing has been seen
    decide_dt: float = 0.1  # s between calls of Navigator.command


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def pursue(
    x: float, y: float, yaw: float, target: tuple[float, float], p: FollowParams, *, final: bool
) -> Twist:
    """Velocity command steering the robot at ``(x, y, yaw)`` towards ``target`` (see module doc)."""
    dx, dy = target[0] - x, target[1] - y
    dist = math.hypot(dx, dy)
    err = _wrap(math.atan2(dy, dx) - yaw)
    wz = max(-p.max_turn, min(p.max_turn, p.turn_gain * err))
    vx = 0.0 if abs(err) > p.turn_in_place else p.cruise * max(0.0, math.cos(err)) ** 2
    if final:
        vx = min(vx, p.speed_gain * dist)
        if dist < 0.05:
            return (0.0, 0.0, 0.0)
    return (vx, 0.0, wz)


@dataclass
class Navigator:
    """Policy-driven (``planner`` given) or straight-to-the-light (``planner`` None) navigation."""

    room_size: tuple[float, float]
    planner: Planner | None
    params: FollowParams = field(default_factory=FollowParams)
    estimate: tuple[float, float] | None = None
    waypoints: np.ndarray | None = None
    mode: str = "search"
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._index = 0
        self._planned_for: tuple[float, float] | None = None
        self._planned_at = (math.inf, math.inf)
        w, h = self.room_size
        self._viewpoints = [(0.0, 0.0), (w / 4, h / 4), (-w / 4, h / 4), (-w / 4, -h / 4), (w / 4, -h / 4)]
        self._turned = 0.0  # rad turned in place at the current search spot
        half = np.asarray(self.room_size, dtype=float) / 2 - self.params.wall_margin
        self._half = np.maximum(half, 0.0)

    def _inside(self, xy: np.ndarray) -> np.ndarray:
        return np.clip(xy, -self._half, self._half)

    def _observe(self, reading: LightReading) -> None:
        if not reading.visible:
            return
        if self.estimate is None:
            self.estimate = reading.estimate
            return
        a = self.params.alpha
        ex, ey = self.estimate
        self.estimate = (ex + a * (reading.estimate[0] - ex), ey + a * (reading.estimate[1] - ey))

    def _replan(self, x: float, y: float) -> None:
        assert self.estimate is not None
        self._planned_for = self.estimate
        self._planned_at = (x, y)
        if self.planner is None:
            self.waypoints = np.zeros((0, 2))
        else:
            cells = self.planner.plan(self.room_size, np.array([x, y]), np.asarray(self.estimate))
            self.waypoints = self._inside(np.asarray(cells, dtype=float).reshape(-1, 2))
            self.plans.append(self.waypoints.copy())
        self._index = 0

    def command(self, x: float, y: float, yaw: float, reading: LightReading) -> Twist:
        """The velocity command for the robot at ``(x, y, yaw)`` given this tick's reading."""
        p = self.params
        self._observe(reading)
        if self.estimate is None:
            self.mode = "search"
            return self._search(x, y, yaw)
        moved = self._planned_for is None or math.dist(self.estimate, self._planned_for) > p.replan_distance
        retry = (
            self.planner is not None
            and self.mode == "approach"
            and math.dist((x, y), self.estimate) > p.replan_far
            and math.dist((x, y), self._planned_at) > p.replan_every
        )
        if self.waypoints is None or moved or retry:
            self._replan(x, y)
        wps = self.waypoints
        assert wps is not None
        if self._index < len(wps):  # skip to the nearest remaining waypoint (after a push or a shortcut)
            rest = wps[self._index :]
            self._index += int(np.argmin((rest[:, 0] - x) ** 2 + (rest[:, 1] - y) ** 2))
        while self._index < len(wps) and math.dist((x, y), wps[self._index]) < p.lookahead:
            self._index += 1
        if self._index < len(wps):
            self.mode = "follow"
            tx, ty = wps[self._index]
            return pursue(x, y, yaw, (float(tx), float(ty)), p, final=False)
        self.mode = "approach"
        tx, ty = self._inside(np.asarray(self.estimate))
        return pursue(x, y, yaw, (float(tx), float(ty)), p, final=True)

    def _search(self, x: float, y: float, yaw: float) -> Twist:
        """Turn a full circle here, then walk to the next viewpoint and turn again (cycling)."""
        p = self.params
        if self._turned < 2.0 * math.pi:
            self._turned += p.search_turn * p.decide_dt
            return (0.0, 0.0, p.search_turn)
        target = self._viewpoints[0]
        if math.dist((x, y), target) < 0.3:
            self._viewpoints.append(self._viewpoints.pop(0))
            self._turned = 0.0
            return (0.0, 0.0, p.search_turn)
        return pursue(x, y, yaw, target, p, final=True)
