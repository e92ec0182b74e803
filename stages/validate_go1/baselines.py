"""The controllers run on every scenario: the policy and five baselines.

- ``policy``: the :class:`~stages.validate_go1.navigator.Navigator` planning with the policy artifact;
- ``chase``: walks to where it last saw the light (the cue's ``latest``);
- ``running_mean``: walks to the mean of its sightings so far (the cue's ``mean``; the earlier
  ``straight`` baseline);
- ``circle_fit``: walks to the least-squares centre of the circle through its sightings (the cue's
  ``centre``);
- ``oracle``: is told the goal and walks there by the shortest free path (the upper bound);
- ``random``: a random walk, blind to the light (the chance level): every ``hold`` seconds it draws
  ``vx ~ U(0, cruise)``, ``yaw_rate ~ U(-max_turn, max_turn)``, or with probability ``pause`` stands
  still and declares it has arrived (so its successes are the chance of stopping in the goal); where the
  body would not fit 0.6 m ahead it turns in place towards the room's centre, then walks straight for a
  second.

Every one but ``random`` searches the same way until it sees the light, stops to declare arrival, and
shapes its commands the same way: they differ only in the point they walk to, and for the policy, how.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stages.common.nav.policy import Policy
from stages.validate_go1.gait import Twist
from stages.validate_go1.navigator import Mode, Navigator
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.planning import PolicyPlanner
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.steering import FollowParams

__all__ = ["BASELINES", "CONTROLLERS", "RandomWalk", "make_controller"]

CONTROLLERS = ("policy", "chase", "running_mean", "circle_fit", "oracle", "random")
BASELINES = CONTROLLERS[1:]


@dataclass
class RandomWalk:
    """Random velocity commands, re-drawn every ``hold`` seconds (module doc)."""

    occupancy: Occupancy
    rng: np.random.Generator
    params: FollowParams = field(default_factory=FollowParams)
    hold: float = 2.0
    pause: float = 0.25
    mode: Mode = Mode.RANDOM
    plans: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._left = 0.0
        self._current: Twist = (0.0, 0.0, 0.0)

    def command(self, t: float, x: float, y: float, yaw: float, reading: LightReading) -> Twist:  # noqa: ARG002
        """The next command; ``t`` and ``reading`` are ignored (the walk is blind)."""
        p = self.params
        if not self.occupancy.free(x + 0.6 * math.cos(yaw), y + 0.6 * math.sin(yaw)):
            centre = math.atan2(-y, -x) - yaw  # towards the room's centre
            inward = math.atan2(math.sin(centre), math.cos(centre))
            if abs(inward) > 0.5:
                self._left, self.mode = 1.0, Mode.RANDOM
                self._current = (p.cruise / 2, 0.0, 0.0)
                return (0.0, 0.0, math.copysign(p.max_turn, inward))
        self._left -= p.decide_dt
        if self._left <= 0.0:
            self._left = self.hold
            self.mode = Mode.RANDOM
            if self.rng.random() < self.pause:
                self._current = (0.0, 0.0, 0.0)
                self.mode = Mode.ARRIVED
            else:
                vx = float(self.rng.uniform(0.0, p.cruise))
                self._current = (vx, 0.0, float(self.rng.uniform(-p.max_turn, p.max_turn)))
        return self._current


def make_controller(
    name: str, scenario: Scenario, policy: Policy, rng: np.random.Generator
) -> Navigator | RandomWalk:
    """A fresh controller ``name`` for one episode of ``scenario``."""
    occupancy = Occupancy(scenario.room_size, scenario.obstacles)
    start = (scenario.start[0], scenario.start[1])
    if name == "random":
        return RandomWalk(occupancy, rng)
    if name == "policy":
        planner = PolicyPlanner(policy, scenario.room_size, scenario.obstacles)
        return Navigator(occupancy, start, "policy", planner=planner)
    if name == "oracle":
        return Navigator(occupancy, start, "oracle", goal=scenario.goal)
    if name in ("chase", "running_mean", "circle_fit"):
        return Navigator(occupancy, start, name)  # type: ignore[arg-type]
    raise ValueError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
