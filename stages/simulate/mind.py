"""A participant's running interpretation during one trial: look, register, re-think where the centre is.

At every decision (controller tick) the participant looks: every fly shown that is in view
(:class:`~stages.simulate.perception.Eyes`) is registered where it seems to be, each fly's sightings kept
apart (the flies are told apart by where they circle); the belief is made from the fly they follow.
Every ``update_s`` seconds (their own pace) they re-think the centre from everything registered so far
(:func:`~stages.simulate.perception.believe`), blended with a remembered place near it, and their strategy
(:class:`~stages.simulate.strategy.Strategy`) turns that centre into where they go (the centre itself, the
near side of the circle, or near the first sighting). Once that target lies within ``commit_m`` of them
they stop re-thinking and walk to it (a participant with a large ``commit_m`` keeps the belief they formed
from afar). Before the fly is seen they head for a remembered
place if they have one (once there with nothing in sight, they give it up), else look around and then
explore. A participant who follows another fly first switches to theirs when that belief is within 2 m,
and starts over from what they saw of their own fly meanwhile. Only seen positions reach the belief.
"""

from __future__ import annotations

import math

import numpy as np

from stages.common.nav.stimulus import FlyPath
from stages.simulate.motion import Body
from stages.simulate.participant import Point, TrialPlan
from stages.simulate.perception import Memory, believe
from stages.simulate.strategy import CENTRE, Strategy

__all__ = ["Mind"]

_LOOK_BEFORE_EXPLORING_S = 4.0


class Mind:
    """One participant's beliefs in one trial (stateful; deterministic for its ``rng``)."""

    def __init__(
        self,
        plan: TrialPlan,
        *,
        flies: tuple[FlyPath, ...],
        follow: tuple[int, ...],
        memory: Memory,
        t0: float,
        rng: np.random.Generator,
        half: float = 5.0,
        strategy: Strategy | None = None,
    ) -> None:
        self.plan, self.flies, self.follow, self.memory, self.rng = plan, flies, list(follow), memory, rng
        self.t0, self.half = t0, half
        self.seen: list[tuple[list[float], list[Point]]] = [([], []) for _ in flies]
        self.first_seen_at: list[float | None] = [None for _ in flies]
        self.strategy = strategy or CENTRE
        self.belief: Point | None = None  # where the person goes (their strategy's target)
        self.centre: Point | None = None  # the believed centre of the followed fly's circle
        self.decided_at: Point | None = None  # where they stood when they last re-thought from sightings
        self.from_memory = False
        self.committed = False
        self.next_update = t0
        self.memory_tried = False

    @property
    def watching(self) -> int:
        """Index (into ``flies``) of the fly followed now."""
        return self.follow[0]

    @property
    def ts(self) -> list[float]:
        """Times the followed fly was seen."""
        return self.seen[self.watching][0]

    @property
    def xys(self) -> list[Point]:
        """Where the followed fly seemed to be at those times."""
        return self.seen[self.watching][1]

    @property
    def first_seen(self) -> float | None:
        """When the followed fly was first seen (None: not yet)."""
        return self.first_seen_at[self.watching]

    @property
    def provisional(self) -> bool:
        """The target is a remembered or explored place, not a belief about the fly: never stop there."""
        return self.from_memory

    def ready(self, t: float) -> bool:
        """Set off: a belief exists and the fly was watched for ``watch_s`` (or the belief is a memory)."""
        if self.belief is None:
            return False
        if self.from_memory or self.first_seen is None:
            return True
        return t - self.first_seen >= self.plan.watch_s

    def _look(self, t: float, body: Body) -> None:
        eyes = self.plan.eyes
        for k, path in enumerate(self.flies):  # every fly shown, in goal order
            fly = path.position(t)
            if eyes.sees(body.x, body.z, body.yaw, fly):
                self.seen[k][0].append(t)
                self.seen[k][1].append(eyes.register(body.x, body.z, fly, self.rng))
                if self.first_seen_at[k] is None:
                    self.first_seen_at[k] = t

    def _think(self, t: float, body: Body) -> None:
        plan = self.plan
        self.next_update = t + plan.update_s * float(self.rng.uniform(0.7, 1.3))
        if self.ts:
            t_arr, xy_arr = np.array(self.ts), np.array(self.xys)
            raw = believe(t_arr, xy_arr, plan.bias)
            near = self.memory.nearest(raw, 2.5) if raw is not None else None
            centre = believe(t_arr, xy_arr, plan.bias, near) if near is not None else raw
            if centre is not None:
                self.centre, self.decided_at = centre, (body.x, body.z)
                self.belief = self.strategy.target(centre, xy_arr, self.decided_at)
            self.from_memory = False
        elif self.belief is None:
            self.belief = self._fallback(t)
        if self.belief is not None and not self.from_memory and len(self.follow) == 1:
            self.committed = math.hypot(self.belief[0] - body.x, self.belief[1] - body.z) < plan.commit_m

    def _fallback(self, t: float) -> Point | None:
        """Nothing seen yet: a remembered place (if any), else, after looking around a while, explore."""
        remembered = None if self.memory_tried else self.memory.pick(self.rng)
        if remembered is not None:
            self.from_memory = True
            return remembered
        if t - self.t0 > _LOOK_BEFORE_EXPLORING_S:
            self.from_memory = True
            lim = self.half - 1.0
            return float(self.rng.uniform(-lim, lim)), float(self.rng.uniform(-lim, lim))
        return None

    def update(self, t: float, body: Body) -> Point | None:
        """Look, maybe re-think; return the current target (None: nothing to go for yet)."""
        self._look(t, body)
        if not self.committed and t >= self.next_update:
            self._think(t, body)
        away = math.inf if self.belief is None else math.dist(self.belief, (body.x, body.z))
        if self.from_memory and not self.ts and away < 0.8:
            self.belief, self.from_memory = None, False  # nothing here: look again, then explore
            self.memory_tried, self.next_update = True, t
        if len(self.follow) > 1 and self.ts and away < 2.0:
            self.follow.pop(0)  # this was the other fly: switch to one's own and start over
            self.belief, self.centre, self.decided_at, self.next_update = None, None, None, t
        return self.belief
