"""The controllers run on every scenario: the policy, the hybrid ``policy+approach`` and five baselines.

- ``policy``: the :class:`~stages.validate_go1.navigator.PolicyNavigator`: the learned policy decides
  where to go and when to stop (``PolicyPlanner.decide``); hand-written code searches and moves the body;
- ``policy+approach`` (hybrid baseline): walks the policy's plan until it exits, then a hand-written local
  controller closes in on the cue's circle centre and stops there by a hand rule (the earlier policy mode);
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

Every one builds its map of walls and boxes from its own range scans (an empty floor of the room's size
at first: :mod:`~stages.validate_go1.mapping`). Every one but ``random`` searches the same way until it
sees the light (:mod:`~stages.validate_go1.search`), and shapes its commands the same way; the hand-written
ones differ only in the point they walk to and stop at, the policy in who decides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stages.common.nav.policy import Policy
from stages.validate_go1.config import BASELINES, CONTROLLERS
from stages.validate_go1.gait import Twist
from stages.validate_go1.mapping import RangeScan
from stages.validate_go1.navigator import Mode, Navigator, PolicyNavigator
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.planning import PolicyPlanner
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.steering import FollowParams

__all__ = ["BASELINES", "CONTROLLERS", "RandomWalk", "make_controller"]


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

    def see(self, scan: RangeScan) -> None:
        """Add a range scan to the map (what it turns away from)."""
        self.occupancy.add_scan(scan)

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
    name: str,
    scenario: Scenario,
    policy: Policy,
    rng: np.random.Generator,
    *,
    view: tuple[float, float] = (math.radians(55.0), 20.0),
    ablate: str = "none",
    seed: int = 0,
) -> Navigator | PolicyNavigator | RandomWalk:
    """A fresh controller ``name`` for one episode of ``scenario``, with an empty map of the room's size
    (walls and boxes come from its scans); ``view``: the light sensor's half angle (rad) and range (m), for
    the search; ``ablate`` and ``seed``: the learned reward's replacement (``PolicyPlanner``)."""
    occupancy = Occupancy(scenario.room_size)
    start = (scenario.start[0], scenario.start[1])
    if name == "random":
        return RandomWalk(occupancy, rng)
    if name in ("policy", "policy+approach"):
        planner = PolicyPlanner(policy, scenario.room_size, ablate=ablate, seed=seed)
        if name == "policy":
            return PolicyNavigator(occupancy, start, planner, view=view)
        return Navigator(occupancy, start, "policy+approach", planner=planner, view=view)
    if name == "oracle":
        return Navigator(occupancy, start, "oracle", goal=scenario.goal, view=view)
    if name in ("chase", "running_mean", "circle_fit"):
        return Navigator(occupancy, start, name, view=view)  # type: ignore[arg-type]
    raise ValueError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
