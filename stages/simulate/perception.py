"""What a simulated participant sees of the fly and what they make of it.

Seeing (:class:`Eyes`): at each decision the participant sees the fly if it lies within their field of
view (``fov_half_deg`` either side of the heading) and, in fog, within ``fog_m``. What they register is
the fly's bearing and range from where they stand, with noise (``bearing_sd_deg``, a range error of
``range_sd`` times the range) and a systematic depth gain ``gain`` (VR distance misjudgement: 1 = right,
> 1 = the fly looks farther away along the line of sight). The result is an observation track in the
format of :mod:`stages.common.nav.belief`.

Interpreting (:func:`believe`): the belief is the centre of the arc seen so far (the cue's Kasa circle
centre, the running mean until the arc pins a circle), pulled toward where the fly was last seen
(``pull_latest``) and toward the arc's mean (``pull_mean``), and blended with a remembered place
(``memory``, the participant's own final beliefs of earlier trials) by ``memory_weight``. The goal is not
an argument: beliefs depend on the observations and the participant's biases only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stages.common.nav.belief import CueSpec, cue_at, observe

__all__ = ["BeliefBias", "Eyes", "Memory", "believe"]

Point = tuple[float, float]
_CUE = CueSpec(min_points=6, min_spread_m=0.12, max_radius_m=4.0)


@dataclass(frozen=True)
class BeliefBias:
    """How one participant, at this point of their learning, turns an arc into a believed centre."""

    pull_latest: float = 0.0
    pull_mean: float = 0.0
    memory_weight: float = 0.0


def believe(t: np.ndarray, xy: np.ndarray, bias: BeliefBias, memory: Point | None = None) -> Point | None:
    """The believed centre from observations ``(t, xy)`` (module doc); None before anything was seen.

    ``belief = c + pull_latest (latest - c) + pull_mean (mean - c)``, ``c`` the cue's centre; with a
    remembered place ``m``: ``(1 - w) belief + w m``, ``w = memory_weight``.
    """
    if len(t) == 0:
        return memory
    cue = cue_at(observe(t, xy), float(t[-1]), _CUE)
    latest, mean, centre = (cue.points[0, i] for i in range(3))
    b = centre + bias.pull_latest * (latest - centre) + bias.pull_mean * (mean - centre)
    if memory is not None:
        w = bias.memory_weight
        b = (1.0 - w) * b + w * np.asarray(memory)
    return float(b[0]), float(b[1])


@dataclass(frozen=True)
class Eyes:
    """One participant's view of the fly in one trial."""

    fov_half_deg: float
    fog_m: float
    bearing_sd_deg: float
    range_sd: float
    gain: float

    def sees(self, x: float, z: float, yaw_deg: float, fly: Point) -> bool:
        """Is the fly within the field of view and the fog from ``(x, z)`` facing ``yaw_deg``?"""
        dx, dz = fly[0] - x, fly[1] - z
        off = (math.degrees(math.atan2(dx, dz)) - yaw_deg + 180.0) % 360.0 - 180.0
        return abs(off) <= self.fov_half_deg and math.hypot(dx, dz) <= self.fog_m

    def register(self, x: float, z: float, fly: Point, rng: np.random.Generator) -> Point:
        """Where the participant places the fly: bearing and range from ``(x, z)``, with noise and gain."""
        dx, dz = fly[0] - x, fly[1] - z
        rng_m = math.hypot(dx, dz)
        bearing = math.atan2(dx, dz) + math.radians(self.bearing_sd_deg) * float(rng.normal())
        seen = max(0.05, rng_m * self.gain * (1.0 + self.range_sd * float(rng.normal())))
        return x + seen * math.sin(bearing), z + seen * math.cos(bearing)


class Memory:
    """Places the participant believes they found the goal at before (their own final beliefs)."""

    def __init__(self) -> None:
        self.places: list[tuple[float, float, int]] = []

    def nearest(self, p: Point, within: float) -> Point | None:
        """The remembered place closest to ``p`` if within ``within`` metres."""
        best = min(self.places, key=lambda m: math.hypot(m[0] - p[0], m[1] - p[1]), default=None)
        if best is None or math.hypot(best[0] - p[0], best[1] - p[1]) > within:
            return None
        return best[0], best[1]

    def visits(self, p: Point, within: float) -> int:
        """How often the place near ``p`` was remembered."""
        near = [m[2] for m in self.places if math.hypot(m[0] - p[0], m[1] - p[1]) <= within]
        return max(near, default=0)

    def pick(self, rng: np.random.Generator) -> Point | None:
        """A remembered place to head for before the fly is seen (more visited places more often)."""
        if not self.places:
            return None
        weights = np.array([m[2] for m in self.places], dtype=float)
        m = self.places[int(rng.choice(len(self.places), p=weights / weights.sum()))]
        return m[0], m[1]

    def remember(self, p: Point, within: float = 2.5) -> None:
        """Fold ``p`` into the nearest place within ``within`` metres (running mean), or add it."""
        for i, (mx, mz, n) in enumerate(self.places):
            if math.hypot(mx - p[0], mz - p[1]) <= within:
                self.places[i] = ((mx * n + p[0]) / (n + 1), (mz * n + p[1]) / (n + 1), n + 1)
                return
        self.places.append((p[0], p[1], 1))
