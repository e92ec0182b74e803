"""How a simulated person reads the fly: where they mean to end, given what they saw (``--strategy``).

Every person forms the same belief about the fly's circle from what they saw
(:func:`~stages.simulate.perception.believe`: its centre, with their biases and memory); the strategy says
where they then go. It is a property of the person, drawn once, and is written to the ground truth only
(never to the raw logs: DeFINE's files hold the movement, nothing of the person's reading of the task).

- ``centre``: the goal is the centre of the fly's circle (DeFINE's instruction, "deduce the hidden goal's
  location using the fly's movement"; the circle rule predicts it).
- ``near``: the person stops on the near side of the fly's path: the point of their believed circle (the
  believed centre, and the radius of what they saw about it) nearest to where they stand when they
  re-think. Plausible as a least-effort reading of "go to the fly": people who treat the fly as the
  target, not as a cue to its centre, intercept the path where it is closest. The circle rule misses
  them by the radius (0.25-1.25 m in training, 1.0-2.0 m in the test block).
- ``first``: the person anchors on where they first saw the fly and adjusts too little toward the centre
  they come to believe (anchoring and adjustment, Tversky and Kahneman 1974): they end at
  ``first + (1 - anchor) (centre - first)``, ``anchor`` their own weight in [0.7, 1].

:meth:`Strategy.intended` gives the noise-free point the person meant (the ground truth's
``strategy_point``): the same rule applied to the true fly (its goal, nominal radius and true position),
from where the person was when they last re-thought (``near``) or when they first saw it (``first``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stages.simulate.errors import SimulateConfigError

__all__ = ["CENTRE", "STRATEGIES", "STRATEGY_CHOICES", "Strategy", "assign_strategies"]

Point = tuple[float, float]
#: The ways of reading the fly, in the order ``mixed`` deals them out.
STRATEGIES = ("centre", "near", "first")
#: What ``--strategy`` takes: one strategy for everyone, or ``mixed`` (each person one of them).
STRATEGY_CHOICES = (*STRATEGIES, "mixed")


@dataclass(frozen=True)
class Strategy:
    """One person's way of reading the fly (``anchor``: ``first``'s weight on the first sighting)."""

    name: str
    anchor: float = 1.0

    def __post_init__(self) -> None:
        if self.name not in STRATEGIES or not 0.0 <= self.anchor <= 1.0:
            msg = f"strategy {self.name!r} (anchor {self.anchor}): use one of {', '.join(STRATEGIES)}"
            raise SimulateConfigError(msg)

    def target(self, centre: Point, seen: np.ndarray, here: Point) -> Point:
        """Where to go from the believed ``centre``, the fly's registered positions ``seen (K, 2)`` (K >= 1,
        in the order seen) and the person's position ``here``."""
        if self.name == "near":
            radius = float(np.median(np.hypot(seen[:, 0] - centre[0], seen[:, 1] - centre[1])))
            return _towards(centre, here, radius)
        if self.name == "first":
            first = (float(seen[0, 0]), float(seen[0, 1]))
            return _blend(first, centre, 1.0 - self.anchor)
        return centre

    def intended(
        self, goal: Point, radius: float, decided_at: Point | None, first_fly: Point | None
    ) -> Point:
        """The point the person meant to end at, on the true fly (module doc). Without a decision
        position (``near``) or a sighting (``first``) the person never read this fly: the goal."""
        if self.name == "near" and decided_at is not None:
            return _towards(goal, decided_at, radius)
        if self.name == "first" and first_fly is not None:
            return _blend(first_fly, goal, 1.0 - self.anchor)
        return goal


def _towards(centre: Point, here: Point, radius: float) -> Point:
    """The point of the circle ``(centre, radius)`` nearest ``here`` (the centre itself if ``here`` is)."""
    dx, dz = here[0] - centre[0], here[1] - centre[1]
    d = math.hypot(dx, dz)
    if d < 1e-9:
        return centre
    return centre[0] + radius * dx / d, centre[1] + radius * dz / d


def _blend(a: Point, b: Point, w: float) -> Point:
    return a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])


def assign_strategies(choice: str, n: int, rng: np.random.Generator) -> list[Strategy]:
    """One strategy per person: ``choice`` for all, or for ``mixed`` an equal deal of :data:`STRATEGIES`
    in an order drawn from ``rng``; ``first``'s anchor is drawn from ``rng`` for every person (so a
    person's anchor does not depend on the choice)."""
    if choice not in STRATEGY_CHOICES:
        msg = f"--strategy {choice!r}: use one of {', '.join(STRATEGY_CHOICES)}"
        raise SimulateConfigError(msg)
    anchors = rng.uniform(0.7, 1.0, n)
    dealt = rng.permutation([STRATEGIES[i % len(STRATEGIES)] for i in range(n)])
    names = [str(s) for s in dealt] if choice == "mixed" else [choice] * n
    return [
        Strategy(name, float(a) if name == "first" else 1.0) for name, a in zip(names, anchors, strict=True)
    ]


#: DeFINE's instruction: the goal is the centre of the fly's circle.
CENTRE = Strategy("centre")
