"""Baselines run on the same scenarios as the policy: straight to the light, and a random walk.

- ``straight``: the :class:`~stages.validate_go1.navigator.Navigator` without a planner: it searches until
  it sees the light, then closes in on the estimate directly (the best a light-seeker can do in an empty
  room, and the yardstick the learned plan's detours are measured against).
- ``random``: a random walk: every ``hold`` seconds a new command is drawn,
  ``vx ~ U(0, cruise)``, ``yaw_rate ~ U(-max_turn, max_turn)``; within ``wall_margin`` (0.8 m) of a wall
  it turns in place to face the room's centre, then walks straight for one second before drawing again.
  It ignores the light: its successes are the chance level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stages.validate_go1.gait import Twist
from stages.validate_go1.navigator import FollowParams, Navigator
from stages.validate_go1.sensing import LightReading

__all__ = ["CONTROLLERS", "RandomWalk", "straight_to_light"]

CONTROLLERS = ("policy", "straight", "random")


def straight_to_light(room_size: tuple[float, float], params: FollowParams | None = None) -> Navigator:
    """The straight-to-the-light baseline."""
    return Navigator(room_size, None, params or FollowParams())


@dataclass
class RandomWalk:
    """Random velocity commands, re-drawn every ``hold`` seconds (the decision tick is ``dt``)."""

    room_size: tuple[float, float]
    rng: np.random.Generator
    params: FollowParams = field(default_factory=lambda: FollowParams(wall_margin=0.8))
    hold: float = 2.0
    dt: float = 0.1
    mode: str = "random"
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._left = 0.0
        self._current: Twist = (0.0, 0.0, 0.0)

    def command(self, x: float, y: float, yaw: float, reading: LightReading) -> Twist:  # noqa: ARG002
        """The next command; ``reading`` is ignored (the walk is blind)."""
        p = self.params
        hx, hy = self.room_size[0] / 2 - p.wall_margin, self.room_size[1] / 2 - p.wall_margin
        if abs(x) > hx or abs(y) > hy:
            inward = math.atan2(-y, -x) - yaw
            inward = math.atan2(math.sin(inward), math.cos(inward))
            if abs(inward) > 0.5:
                self._left = 1.0
                self._current = (p.cruise / 2, 0.0, 0.0)
                return (0.0, 0.0, math.copysign(p.max_turn, inward))
        self._left -= self.dt
        if self._left <= 0.0:
            self._left = self.hold
            vx = float(self.rng.uniform(0.0, p.cruise))
            self._current = (vx, 0.0, float(self.rng.uniform(-p.max_turn, p.max_turn)))
        return self._current
