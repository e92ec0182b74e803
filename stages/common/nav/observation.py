"""The observation stream: every fly shown, sample by sample, marked in or out of the observer's view.

One stream serves training (what the participant could see, from the logged pose and yaw) and the robot
(what its camera detects), so a model is fed the same thing in both. The input is every fly the trial
showed (both when two goals are shown), in the trial's goal order from DeFINE's settings: never ordered or
marked by which goal the person ended at. The output is a :class:`Sightings`: every finite fly sample
with its time, its fly index and whether it was in view (:class:`ViewSpec`) from where the observer stood
and faced at that time. Out-of-view samples stay in the stream (their times and count are what an
observer knows: "I looked away"), but only in-view samples' positions ever reach a model
(:meth:`Sightings.seen`; the learned reward reads nothing else, ``stages.common.nav.reward_features``).

Causality: :meth:`Sightings.until` keeps the samples at or before a query time; the pose used for a
sample is the last logged pose at or before it (held, never interpolated toward a later pose).

Field of view (``ViewSpec`` default): DeFINE renders through Unity's default camera, whose vertical field
of view is 60 degrees (``Camera.fieldOfView``; DeFINE's settings do not change it); on a 16:9 display
(DeFINE's keyboard scenarios run on a monitor) the horizontal half angle is
``atan(tan(30 deg) * 16 / 9)`` = 45.7 degrees either side of the heading. No range limit (DeFINE's fog,
``use_fog_in_test``, hides the fly beyond its fog distance; pass ``max_range_m`` for it). The simulated
participants' own fields of view (38-55 degrees, ``stages.simulate.participant``) bracket this value;
the model is not told theirs.

Frames: room frame, metres; yaw in radians counter-clockwise from +x (``docs/FORMAT.md``).

For the robot, :class:`SightingStream` appends detections one at a time (amortised O(1), no refit) and
gives the :class:`Sightings` so far.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from schemas.errors import ConfigError

__all__ = [
    "DEFAULT_HALF_ANGLE_DEG",
    "SightingStream",
    "Sightings",
    "ViewSpec",
    "episode_flies",
    "sightings_from_episode",
]

#: Unity's default 60 degree vertical field of view on a 16:9 display, as a horizontal half angle.
DEFAULT_HALF_ANGLE_DEG = round(math.degrees(math.atan(math.tan(math.radians(30.0)) * 16.0 / 9.0)), 1)

FlyTrackPair = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class ViewSpec:
    """The observer's field of view: ``half_angle_deg`` either side of the heading, within ``max_range_m``
    (None: no limit). Serialised into the policy artifact (:meth:`to_dict`)."""

    half_angle_deg: float = DEFAULT_HALF_ANGLE_DEG
    max_range_m: float | None = None

    def __post_init__(self) -> None:
        if not (0.0 < self.half_angle_deg <= 180.0):
            raise ConfigError(f"view: half_angle_deg {self.half_angle_deg} must be in (0, 180]")
        if self.max_range_m is not None and not (self.max_range_m > 0 and math.isfinite(self.max_range_m)):
            raise ConfigError(f"view: max_range_m {self.max_range_m} must be a positive number or None")

    def in_view(self, pose_xy: np.ndarray, yaw: np.ndarray, fly_xy: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: is each ``fly_xy (N, 2)`` in view from ``pose_xy (N, 2)`` facing ``yaw (N,)``?"""
        d = np.asarray(fly_xy, dtype=np.float64) - np.asarray(pose_xy, dtype=np.float64)
        bearing = np.arctan2(d[:, 1], d[:, 0]) - np.asarray(yaw, dtype=np.float64)
        off = np.abs((bearing + np.pi) % (2 * np.pi) - np.pi)
        ok = off <= math.radians(self.half_angle_deg) + 1e-12
        if self.max_range_m is not None:
            ok &= np.hypot(d[:, 0], d[:, 1]) <= self.max_range_m
        return np.asarray(ok, dtype=bool)

    def to_dict(self) -> dict[str, Any]:
        return {"half_angle_deg": self.half_angle_deg, "max_range_m": self.max_range_m}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ViewSpec:
        rng = data.get("max_range_m")
        return cls(
            half_angle_deg=float(data["half_angle_deg"]), max_range_m=None if rng is None else float(rng)
        )


@dataclass(frozen=True)
class Sightings:
    """Fly samples ``t (N,)`` s, ``xy (N, 2)`` m, ``fly (N,)`` index of the fly shown, ``in_view (N,)``;
    sorted by time (ties by fly). ``n_flies``: how many flies were shown (some may have no sample yet)."""

    t: np.ndarray
    xy: np.ndarray
    fly: np.ndarray
    in_view: np.ndarray
    n_flies: int = 1

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        if (
            self.t.ndim != 1
            or self.xy.shape != (n, 2)
            or self.fly.shape != (n,)
            or self.in_view.shape != (n,)
        ):
            shapes = (self.t.shape, self.xy.shape, self.fly.shape, self.in_view.shape)
            raise ConfigError(f"sightings: need t (N,), xy (N, 2), fly (N,), in_view (N,); got {shapes}")
        if not (np.all(np.isfinite(self.t)) and np.all(np.isfinite(self.xy))) or np.any(np.diff(self.t) < 0):
            raise ConfigError("sightings: times must be finite and sorted, positions finite")
        if n and (self.fly.min() < 0 or self.fly.max() >= self.n_flies):
            raise ConfigError(f"sightings: fly indices must lie in 0..{self.n_flies - 1}")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def _rows(self, keep: np.ndarray) -> Sightings:
        return Sightings(self.t[keep], self.xy[keep], self.fly[keep], self.in_view[keep], self.n_flies)

    def until(self, t: float) -> Sightings:
        """The samples at or before ``t`` (what an observer can know at ``t``)."""
        return self._rows(slice(0, int(np.searchsorted(self.t, t, side="right"))))  # type: ignore[arg-type]

    def seen(self) -> Sightings:
        """Only the in-view samples (the only positions a model may read)."""
        return self._rows(self.in_view)

    @classmethod
    def empty(cls, n_flies: int = 1) -> Sightings:
        z = np.zeros(0)
        return cls(z, np.zeros((0, 2)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool), n_flies)


def _pose_at(pose_t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Index of the last pose at or before each time (the first pose for times before it)."""
    return np.clip(np.searchsorted(pose_t, times, side="right") - 1, 0, len(pose_t) - 1)


def sightings_from_episode(
    flies: Sequence[FlyTrackPair],
    pose_t: np.ndarray,
    pose_xy: np.ndarray,
    pose_yaw: np.ndarray,
    view: ViewSpec | None = None,
) -> Sightings:
    """Every finite sample of every fly shown (``flies``: ``(t (N,), xy (N, 2))`` per fly, in the trial's
    goal order), each marked in or out of ``view`` from the last logged pose at or before it."""
    view = view or ViewSpec()
    pose_t = np.asarray(pose_t, dtype=np.float64).reshape(-1)
    pose_xy = np.asarray(pose_xy, dtype=np.float64).reshape(-1, 2)
    pose_yaw = np.asarray(pose_yaw, dtype=np.float64).reshape(-1)
    if not (pose_t.shape[0] == pose_xy.shape[0] == pose_yaw.shape[0] > 0):
        raise ConfigError(
            f"sightings: pose needs t, xy, yaw of one length > 0, got {len(pose_t)}, "
            f"{len(pose_xy)}, {len(pose_yaw)}"
        )
    finite = np.all(np.isfinite(pose_xy)) and np.all(np.isfinite(pose_yaw)) and np.all(np.isfinite(pose_t))
    if not finite or np.any(np.diff(pose_t) < 0):
        raise ConfigError("sightings: pose times must be finite and sorted, positions and yaw finite")
    ts, xys, ids = [], [], []
    for k, (raw_t, raw_xy) in enumerate(flies):
        ft = np.asarray(raw_t, dtype=np.float64).reshape(-1)
        fxy = np.asarray(raw_xy, dtype=np.float64).reshape(-1, 2)
        if fxy.shape[0] != ft.shape[0]:
            raise ConfigError(f"sightings: fly {k} has {ft.shape[0]} times but {fxy.shape[0]} positions")
        keep = np.isfinite(ft) & np.all(np.isfinite(fxy), axis=1)
        ts.append(ft[keep])
        xys.append(fxy[keep])
        ids.append(np.full(int(keep.sum()), k, dtype=np.int64))
    if not ts:
        return Sightings.empty(1)
    t, xy, fly = np.concatenate(ts), np.concatenate(xys), np.concatenate(ids)
    order = np.lexsort((fly, t))
    t, xy, fly = t[order], xy[order], fly[order]
    at = _pose_at(pose_t, t)
    in_view = view.in_view(pose_xy[at], pose_yaw[at], xy)
    return Sightings(t, xy, fly, in_view, n_flies=len(flies))


def episode_flies(episode: Any) -> tuple[FlyTrackPair, ...]:
    """The flies an episode shows: ``episode.flies`` (every fly shown, in goal order; empty when the trial's
    fly is unknown). Never ``stimulus_xy``: that is the fly of the goal the person was resolved to, which is
    outcome information (evaluation only). An episode without ``flies`` predates episode format 3."""
    flies = getattr(episode, "flies", None)
    if flies is None:
        where = getattr(episode, "path", "episode")
        raise ConfigError(f"{where}: no 'flies' (episode format 3); re-run `miracle ingest` on the raw logs")
    return tuple((np.asarray(t, dtype=np.float64), np.asarray(xy, dtype=np.float64)) for t, xy in flies)


class SightingStream:
    """Detections appended one at a time (the robot's form): :meth:`add` one sample, :meth:`sightings` the
    stream so far. Times must not decrease. Storage doubles as needed (amortised O(1) per detection)."""

    def __init__(self, n_flies: int = 1, view: ViewSpec | None = None, capacity: int = 256) -> None:
        if n_flies < 1:
            raise ConfigError(f"sightings: n_flies {n_flies} must be at least 1")
        self.n_flies = n_flies
        self.view = view or ViewSpec()
        self._t = np.zeros(capacity)
        self._xy = np.zeros((capacity, 2))
        self._fly = np.zeros(capacity, dtype=np.int64)
        self._in = np.zeros(capacity, dtype=bool)
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def _grow(self) -> None:
        cap = 2 * max(1, self._t.shape[0])
        self._t = np.resize(self._t, cap)
        self._xy = np.resize(self._xy, (cap, 2))
        self._fly = np.resize(self._fly, cap)
        self._in = np.resize(self._in, cap)

    def add(self, t: float, fly_xy: np.ndarray, *, fly: int = 0, in_view: bool = True) -> None:
        """Append one detection of fly ``fly`` at ``fly_xy`` (metres) at time ``t`` (s)."""
        xy = np.asarray(fly_xy, dtype=np.float64).reshape(2)
        if not (math.isfinite(t) and np.all(np.isfinite(xy))):
            raise ConfigError(f"sightings: detection at t={t} xy={xy.tolist()} must be finite")
        if self._n and t < self._t[self._n - 1]:
            raise ConfigError(
                f"sightings: detection at t={t} is before the last one ({self._t[self._n - 1]})"
            )
        if not 0 <= fly < self.n_flies:
            raise ConfigError(f"sightings: fly {fly} is not in 0..{self.n_flies - 1}")
        if self._n == self._t.shape[0]:
            self._grow()
        i = self._n
        self._t[i], self._xy[i], self._fly[i], self._in[i] = t, xy, fly, in_view
        self._n += 1

    def observe(self, t: float, pose_xy: np.ndarray, yaw: float, fly_xy: np.ndarray, *, fly: int = 0) -> bool:
        """Append the fly's position at ``t`` marked in or out of view from ``pose_xy``, ``yaw`` (the
        training stream's rule); returns whether it was in view."""
        seen = bool(
            self.view.in_view(np.reshape(pose_xy, (1, 2)), np.array([yaw]), np.reshape(fly_xy, (1, 2)))[0]
        )
        self.add(t, fly_xy, fly=fly, in_view=seen)
        return seen

    def sightings(self) -> Sightings:
        """The stream so far as :class:`Sightings` (copies)."""
        n = self._n
        return Sightings(
            self._t[:n].copy(), self._xy[:n].copy(), self._fly[:n].copy(), self._in[:n].copy(), self.n_flies
        )
