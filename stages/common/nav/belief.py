"""The observer's cue: what someone watching the stimulus can know at time ``t``, from what they saw.

The belief of the domain model (``stages.common.nav``): hand-written estimators of where the goal is,
read by the fitted rules (``stages.train.rules``), the ``circle`` ablation
(``stages.common.nav.reward_features``) and the robot's ``LightMemory``; the learned reward
(``stages.common.nav.reward``) never reads them.

One function serves training (the human saw the fly) and the robot (it senses the light), so the model is
fed the same quantities in both. The input is a :class:`StimulusTrack`, the stimulus samples the observer
saw (times and positions, room frame, metres; occluded or unseen samples are simply absent). The output at
query times ``q`` is a :class:`CueTrack`; every value at ``q`` depends only on samples with ``t <= q``
(causal) and on nothing else: no goal, no settings, no future.

At each query time, with ``k`` samples seen so far:

- ``latest``: the last position seen (where the stimulus is now, as far as the observer knows);
- ``mean``: the mean of the positions seen (the centre of a full circle, biased toward the seen arc);
- ``centre``: the least-squares circle centre of the positions seen (Kasa's algebraic fit: minimise
  ``sum_i (x_i^2 + y_i^2 + D x_i + E y_i + F)^2``, centre ``(-D/2, -E/2)``), computed for all query times
  at once from running sums; while the seen arc is too short to pin a circle (fewer than
  ``min_points`` samples, a spread under ``min_spread_m``, or a fitted radius over ``max_radius_m``) it
  falls back to ``mean``;
- ``seen_s``: seconds since the first sample seen; ``spread_m``: the square root of the smaller
  eigenvalue of the seen positions' covariance (0 for points on a line; ``r / sqrt(2)`` for a full circle
  of radius ``r``), which says how well the arc determines a circle; ``fitted``: whether ``centre`` is the
  circle fit (1) or the fallback (0).

Before the first sample every point is NaN and the scalars are 0.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from schemas.errors import ConfigError

__all__ = [
    "CUE_POINTS",
    "CUE_SCALARS",
    "CueSpec",
    "CueTrack",
    "StimulusTrack",
    "cue_at",
    "cue_track",
    "observe",
]

#: The reference points of the cue, in the order of :attr:`CueTrack.points`.
CUE_POINTS = ("latest", "mean", "centre")
#: The scalars of the cue, in the order of :attr:`CueTrack.scalars`.
CUE_SCALARS = ("seen_s", "spread_m", "fitted")


@dataclass(frozen=True)
class CueSpec:
    """When the circle fit is trusted (serialised into the policy artifact with :meth:`to_dict`)."""

    min_points: int = 8
    min_spread_m: float = 0.15
    max_radius_m: float = 5.0

    def __post_init__(self) -> None:
        if self.min_points < 3 or not (self.min_spread_m >= 0 and self.max_radius_m > 0):
            msg = f"cue: min_points {self.min_points} must be >= 3, spreads and radii non-negative"
            raise ConfigError(msg)

    def to_dict(self) -> dict[str, float | int]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, float | int]) -> CueSpec:
        return cls(
            min_points=int(data["min_points"]),
            min_spread_m=float(data["min_spread_m"]),
            max_radius_m=float(data["max_radius_m"]),
        )


@dataclass(frozen=True)
class StimulusTrack:
    """Stimulus samples the observer saw: ``t (N,)`` non-decreasing seconds, ``xy (N, 2)`` finite metres."""

    t: np.ndarray
    xy: np.ndarray

    def __post_init__(self) -> None:
        if self.t.ndim != 1 or self.xy.shape != (self.t.shape[0], 2):
            raise ConfigError(f"cue: need t (N,) and xy (N, 2), got {self.t.shape} and {self.xy.shape}")
        if np.any(np.diff(self.t) < 0) or not (np.all(np.isfinite(self.t)) and np.all(np.isfinite(self.xy))):
            raise ConfigError("cue: stimulus times must be finite and non-decreasing, positions finite")

    def __len__(self) -> int:
        return int(self.t.shape[0])


@dataclass(frozen=True)
class CueTrack:
    """The cue at ``T`` query times: ``points (T, 3, 2)`` in :data:`CUE_POINTS` order, ``scalars (T, 3)``."""

    times: np.ndarray
    points: np.ndarray
    scalars: np.ndarray

    def point(self, name: str) -> np.ndarray:
        """``(T, 2)`` one reference point over time (``latest``, ``mean`` or ``centre``)."""
        return self.points[:, CUE_POINTS.index(name)]

    def scalar(self, name: str) -> np.ndarray:
        """``(T,)`` one scalar over time (``seen_s``, ``spread_m`` or ``fitted``)."""
        return self.scalars[:, CUE_SCALARS.index(name)]


def observe(t: np.ndarray, xy: np.ndarray, visible: np.ndarray | None = None) -> StimulusTrack:
    """The observer's track from raw samples: rows not ``visible`` or not finite are dropped."""
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if xy.shape[0] != t.shape[0]:
        raise ConfigError(f"cue: {t.shape[0]} times but {xy.shape[0]} positions")
    keep = np.isfinite(t) & np.all(np.isfinite(xy), axis=1)
    if visible is not None:
        keep &= np.asarray(visible, dtype=bool).reshape(-1)
    return StimulusTrack(t[keep], xy[keep])


def _running_sums(xy: np.ndarray) -> np.ndarray:
    """``(N + 1, 9)`` prefix sums of 1, x, y, xx, xy, yy, xz, yz, z (``z = x^2 + y^2``); row 0 is zeros."""
    x, y = xy[:, 0], xy[:, 1]
    z = x * x + y * y
    terms = np.stack([np.ones_like(x), x, y, x * x, x * y, y * y, x * z, y * z, z], axis=-1)
    return np.concatenate([np.zeros((1, 9)), np.cumsum(terms, axis=0)], axis=0)


def _fit(sums: np.ndarray, spec: CueSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Means ``(T, 2)``, fitted centres ``(T, 2)`` (NaN where not trusted) and spreads ``(T,)``."""
    n = np.maximum(sums[:, 0], 1.0)
    mx, my = sums[:, 1] / n, sums[:, 2] / n
    # central second moments of the seen points
    cxx, cxy, cyy = sums[:, 3] / n - mx * mx, sums[:, 4] / n - mx * my, sums[:, 5] / n - my * my
    half_tr, det = (cxx + cyy) / 2, cxx * cyy - cxy * cxy
    spread = np.sqrt(np.clip(half_tr - np.sqrt(np.clip(half_tr**2 - det, 0, None)), 0, None))
    # Kasa's normal equations, in coordinates centred on the mean: [[cxx, cxy], [cxy, cyy]] c = b / 2
    mz = sums[:, 8] / n
    bx = sums[:, 6] / n - mx * mz - 2 * (mx * cxx + my * cxy)
    by = sums[:, 7] / n - my * mz - 2 * (mx * cxy + my * cyy)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (cyy * bx - cxy * by) / (2 * det)
        uy = (cxx * by - cxy * bx) / (2 * det)
    centre = np.stack([mx + ux, my + uy], axis=-1)
    radius = np.sqrt(ux * ux + uy * uy + cxx + cyy)
    ok = (sums[:, 0] >= spec.min_points) & (spread >= spec.min_spread_m) & (radius <= spec.max_radius_m)
    ok &= np.all(np.isfinite(centre), axis=1)
    centre[~ok] = np.nan
    return np.stack([mx, my], axis=-1), centre, spread


def cue_track(track: StimulusTrack, times: np.ndarray, spec: CueSpec | None = None) -> CueTrack:
    """The cue (module doc) at each of ``times``, from the samples of ``track`` at or before each time."""
    spec = spec or CueSpec()
    q = np.asarray(times, dtype=np.float64).reshape(-1)
    k = np.searchsorted(track.t, q, side="right")  # samples seen by each query time
    n_q = q.shape[0]
    points = np.full((n_q, len(CUE_POINTS), 2), np.nan)
    scalars = np.zeros((n_q, len(CUE_SCALARS)))
    seen = k > 0
    if len(track) and np.any(seen):
        origin = track.xy[0]
        sums = _running_sums(track.xy - origin)[k[seen]]
        mean, centre, spread = _fit(sums, spec)
        fitted = np.all(np.isfinite(centre), axis=1)
        points[seen, 0] = track.xy[k[seen] - 1]
        points[seen, 1] = mean + origin
        points[seen, 2] = np.where(fitted[:, None], centre, mean) + origin
        scalars[seen, 0] = q[seen] - track.t[0]
        scalars[seen, 1] = spread
        scalars[seen, 2] = fitted
    return CueTrack(times=q, points=points, scalars=scalars)


def cue_at(track: StimulusTrack, t: float, spec: CueSpec | None = None) -> CueTrack:
    """The cue at the single time ``t`` (a one-row :class:`CueTrack`), e.g. for a robot replanning now."""
    return cue_track(track, np.array([t]), spec)
