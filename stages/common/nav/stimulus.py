"""The fly as DeFINE moves it: one motion model for the simulator (what people see) and for ingest.

DeFINE's ``FlyController`` (one per goal) runs in Unity's ``FixedUpdate`` (every ``FIXED_DT`` = 0.02 s,
Unity's default) and places the fly, relative to its goal ``(g_x, g_z)`` at Unity time ``T``
(``Time.time``), at

    x = g_x + (r + o(T)) cos(s T),    z = g_z + (r + o(T)) sin(s T),    height h(T),

with ``r`` the block's radius (``fly_training_radius`` / ``fly_test_radius``) and ``s`` = ``fly_speed``.
The radial offset ``o`` and the height ``h`` are each a bounded random walk: they move by
``fly_offset_step_size`` per fixed step (``step / FIXED_DT`` m/s) toward a target drawn uniformly from
``[-fly_offset, fly_offset]`` (heights: from ``[fly_min_height, fly_max_height]``) and draw a new target
once they pass it. Here each walk is the piecewise linear path through its targets at that speed, sampled
at the fixed steps (DeFINE's overshoot of at most one step is not kept, so ``|o| <= fly_offset`` and ``h``
stays within its bounds). The circle's phase uses the query time itself, so with ``fly_offset = 0`` (or a
zero step) the track is exactly the nominal circle.

DeFINE does not log the fly, and its walk runs on through the session; neither can be recovered. A track
here is one realisation that starts at the trial's first raw time ``t0`` from a random state drawn from a
seed (:func:`fly_seed`: a hash of scenario, session, trial, goal index and ``t0``; no personal data, no
pseudonym key). The simulator and ingest use the same seed, so ingest's reconstruction of a simulated trial
is the fly its participant saw; on real data it is a plausible fly, marked reconstructed.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from schemas.errors import ConfigError

__all__ = [
    "FIXED_DT",
    "MAX_DURATION_S",
    "MAX_METRES",
    "FlyPath",
    "FlySpec",
    "FlyTrack",
    "fly_path",
    "fly_seed",
    "fly_track",
]

#: Unity's default ``Time.fixedDeltaTime``: the fly moves once per fixed step.
FIXED_DT = 0.02
#: The longest walk built (6 h of fixed steps, 8.6 MB per walk); DeFINE trials last at most ``trial_time``.
MAX_DURATION_S = 6 * 3600.0
#: The largest jitter, step or height magnitude taken (metres; a DeFINE room is 10 m across).
MAX_METRES = 1000.0
_BATCH = 64  # walk targets drawn per batch (a prefix-stable stream: longer tracks extend shorter ones)


@dataclass(frozen=True)
class FlySpec:
    """One block's fly, in DeFINE's setting names (metres, rad/s)."""

    radius: float
    speed: float
    offset: float = 0.0
    step: float = 0.0
    min_height: float = 1.0
    max_height: float = 1.0

    def __post_init__(self) -> None:
        values = (self.radius, self.speed, self.offset, self.step, self.min_height, self.max_height)
        if not all(math.isfinite(v) for v in values):
            raise ConfigError(f"fly: settings must be finite numbers, got {values}")
        jitter = (self.offset, self.step, abs(self.min_height), abs(self.max_height))
        if max(jitter) > MAX_METRES:
            msg = (
                f"fly: fly_offset {self.offset}, fly_offset_step_size {self.step} and heights "
                f"{self.min_height}..{self.max_height} must be within {MAX_METRES:g} m"
            )
            raise ConfigError(msg)
        if self.radius < 0 or self.offset < 0 or self.step < 0 or self.min_height > self.max_height:
            msg = (
                f"fly: radius {self.radius}, fly_offset {self.offset} and fly_offset_step_size {self.step} "
                f"must be >= 0 and fly_min_height {self.min_height} <= fly_max_height {self.max_height}"
            )
            raise ConfigError(msg)

    @property
    def nominal_height(self) -> float:
        """``(fly_min_height + fly_max_height) / 2``."""
        return (self.min_height + self.max_height) / 2.0

    @classmethod
    def from_environment(cls, env: Mapping[str, Any], radius: float) -> FlySpec:
        """The fly of DeFINE's ``environmentSettings`` (``fly_speed`` required; no jitter and a height of
        1 m where the jitter and height keys are absent)."""
        return cls(
            radius=radius,
            speed=float(env["fly_speed"]),
            offset=float(env.get("fly_offset", 0.0)),
            step=float(env.get("fly_offset_step_size", 0.0)),
            min_height=float(env.get("fly_min_height", 1.0)),
            max_height=float(env.get("fly_max_height", 1.0)),
        )


@dataclass(frozen=True)
class FlyTrack:
    """The fly at ``N`` query times: ``xy (N, 2)`` room metres (DeFINE x, z), ``height``, ``offset`` (N,)."""

    times: np.ndarray
    xy: np.ndarray
    height: np.ndarray
    offset: np.ndarray


def fly_seed(scenario: str, session: int, trial: int, goal_index: int, t0: float) -> int:
    """A 64-bit seed from what identifies a trial's fly without naming anyone (``t0`` = first raw time)."""
    text = f"miracle-fly/1|{scenario}|{session}|{trial}|{goal_index}|{float(t0)!r}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


def _walk(lo: float, hi: float, speed: float, n_steps: int, rng: np.random.Generator) -> np.ndarray:
    """``(n_steps + 1,)`` values of a walk toward uniform targets in ``[lo, hi]`` at ``speed`` per step.

    A step that crosses half the range reaches a new target (nearly) every step: then each step's value is
    drawn afresh, which bounds the work (targets are about a third of the range apart, so otherwise about
    ``1.5 n_steps`` targets at most are drawn).
    """
    if hi <= lo or speed <= 0:
        return np.full(n_steps + 1, (lo + hi) / 2.0)
    if speed >= (hi - lo) / 2.0:
        return rng.uniform(lo, hi, n_steps + 1)
    knots = [np.array([rng.uniform(lo, hi)])]
    reach = 0.0
    while reach <= n_steps:
        batch = rng.uniform(lo, hi, _BATCH)
        previous = float(knots[-1][-1])
        reach += float(np.abs(np.diff(batch, prepend=previous)).sum()) / speed
        knots.append(batch)
    values = np.concatenate(knots)
    at = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(values)) / speed)])
    return np.asarray(np.interp(np.arange(n_steps + 1, dtype=np.float64), at, values), dtype=np.float64)


@dataclass(frozen=True)
class FlyPath:
    """One fly's walk from ``t0`` over ``len(offset) - 1`` fixed steps; :meth:`at` places it in time."""

    t0: float
    centre: tuple[float, float]
    spec: FlySpec
    offset: np.ndarray
    height: np.ndarray

    def _steps(self, q: np.ndarray) -> np.ndarray:
        k = np.floor(np.clip(q - self.t0, 0.0, None) / FIXED_DT + 1e-9).astype(np.int64)
        return np.asarray(np.minimum(k, self.offset.shape[0] - 1), dtype=np.int64)

    def at(self, times: np.ndarray) -> FlyTrack:
        """The fly at ``times``; each sees the last fixed step at or before it (clamped to the span)."""
        q = np.asarray(times, dtype=np.float64).reshape(-1)
        if not np.all(np.isfinite(q)):
            raise ConfigError("fly: query times must be finite")
        k = self._steps(q)
        offset, height = self.offset[k], self.height[k]
        rho = np.maximum(self.spec.radius + offset, 0.0)
        phase = q * self.spec.speed
        xy = np.column_stack((self.centre[0] + rho * np.cos(phase), self.centre[1] + rho * np.sin(phase)))
        return FlyTrack(times=q, xy=xy, height=height, offset=offset)

    def position(self, t: float) -> tuple[float, float]:
        """``(x, z)`` at one time (the simulator asks this at every decision)."""
        k = min(math.floor(max(t - self.t0, 0.0) / FIXED_DT + 1e-9), self.offset.shape[0] - 1)
        rho = max(self.spec.radius + float(self.offset[k]), 0.0)
        phase = t * self.spec.speed
        return self.centre[0] + rho * math.cos(phase), self.centre[1] + rho * math.sin(phase)


def fly_path(t0: float, duration: float, centre: tuple[float, float], spec: FlySpec, seed: int) -> FlyPath:
    """The walk (module doc) started at ``t0`` and covering ``duration`` seconds; deterministic for ``seed``.

    Prefix-stable: a longer ``duration`` extends a shorter one, so the simulator (a path over the whole trial
    time limit) and ingest (a path up to the last logged row) agree wherever both are defined.
    """
    if not (math.isfinite(t0) and math.isfinite(duration) and 0 <= duration <= MAX_DURATION_S):
        msg = (
            f"fly: start time {t0} and duration {duration} s must be finite, duration 0-{MAX_DURATION_S:g} s"
        )
        raise ConfigError(msg)
    n_steps = math.floor(duration / FIXED_DT + 1e-9)
    radial_rng, height_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    offset = _walk(-spec.offset, spec.offset, spec.step, n_steps, radial_rng)
    height = _walk(spec.min_height, spec.max_height, spec.step, n_steps, height_rng)
    return FlyPath(
        t0=float(t0), centre=(float(centre[0]), float(centre[1])), spec=spec, offset=offset, height=height
    )


def fly_track(
    times: np.ndarray, t0: float, centre: tuple[float, float], spec: FlySpec, seed: int
) -> FlyTrack:
    """The fly at ``times`` (Unity seconds) for a walk started at ``t0`` (times before ``t0`` see its first
    state); the same as ``fly_path(t0, max(times) - t0, ...).at(times)``."""
    q = np.asarray(times, dtype=np.float64).reshape(-1)
    if not (math.isfinite(t0) and np.all(np.isfinite(q))):
        raise ConfigError("fly: times and t0 must be finite")
    duration = max(float(q.max()) - t0, 0.0) if q.size else 0.0
    return fly_path(t0, duration, centre, spec, seed).at(q)
