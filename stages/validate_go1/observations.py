"""The robot's observation stream: each detection appended once, the cue updated in constant time.

Every visible light reading becomes a sighting (time, room-frame position, in view) appended to the
robot's form of the team's observation stream (``stages.common.nav.observation.SightingStream``: amortised
O(1) per detection; :meth:`Observations.sightings` gives the ``Sightings`` so far, what a policy deciding
from sightings reads). The cue (``stages.common.nav.belief``: latest, mean, circle centre, seen time, spread,
fit flag) is computed from running sums kept as detections arrive: the same nine sums ``cue_track``
accumulates from scratch (relative to the first sighting, in the same order), so :meth:`Observations.cue`
equals ``cue_at(observe(t, xy), now, spec)`` to the last bit while costing the same at the 10th sighting
as at the 1,000th: no refit of all sightings each tick.
"""

from __future__ import annotations

import numpy as np

from stages.common.nav.belief import CUE_POINTS, CUE_SCALARS, CueSpec, CueTrack, _fit
from stages.common.nav.observation import Sightings, SightingStream, ViewSpec

__all__ = ["Observations"]


class Observations:
    """Sightings of one light so far and the cue they give (module doc)."""

    def __init__(self, spec: CueSpec | None = None, view: ViewSpec | None = None) -> None:
        self.spec = spec or CueSpec()
        self.stream = SightingStream(1, view)
        self._first_t = 0.0
        self._origin = np.zeros(2)
        self._latest = np.zeros(2)
        self._sums = np.zeros(9)
        self._cue: CueTrack | None = None

    def __len__(self) -> int:
        return len(self.stream)

    @property
    def seen(self) -> bool:
        return len(self.stream) > 0

    @property
    def latest(self) -> np.ndarray:
        """The last sighting's position (zeros before the first)."""
        return self._latest.copy()

    def sightings(self) -> Sightings:
        """The stream so far (every detection, in view)."""
        return self.stream.sightings()

    def add(self, t: float, x: float, y: float) -> None:
        """Append a detection at time ``t`` of the light at ``(x, y)`` (``ConfigError`` if ``t`` is before the
        last one)."""
        self.stream.add(t, np.array([x, y]))
        if len(self.stream) == 1:
            self._first_t, self._origin = t, np.array([x, y])
        self._latest = np.array([x, y])
        u, v = x - self._origin[0], y - self._origin[1]
        z = u * u + v * v
        self._sums += (1.0, u, v, u * u, u * v, v * v, u * z, v * z, z)
        self._cue = None

    def cue(self, now: float) -> CueTrack:
        """The cue at ``now`` (one row, as ``cue_at``), from the running sums: O(1) per call."""
        cached = self._cue
        if cached is not None and cached.times[0] == now:
            return cached
        points = np.full((1, len(CUE_POINTS), 2), np.nan)
        scalars = np.zeros((1, len(CUE_SCALARS)))
        if self.seen:
            mean, centre, spread = _fit(self._sums[None, :], self.spec)
            fitted = bool(np.all(np.isfinite(centre[0])))
            points[0, 0] = self._latest
            points[0, 1] = mean[0] + self._origin
            points[0, 2] = (centre[0] if fitted else mean[0]) + self._origin
            scalars[0] = (now - self._first_t, spread[0], float(fitted))
        self._cue = CueTrack(times=np.array([now], dtype=np.float64), points=points, scalars=scalars)
        return self._cue
