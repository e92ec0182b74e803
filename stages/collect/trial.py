"""Check one posted trial and compute DeFINE's results from its frames (the page is never trusted).

The frames must be what DeFINE's tracker would log for this trial: row 0 at the trial's start pose, times
strictly increasing after the previous trial's end, within the trial's time limit, finite positions that a
keyboard walker can reach (no step faster than ``max_forward_speed``, inside the walls while they stand),
yaw in [0, 360). ``distance``, ``score``, ``time`` and ``path_length`` are computed here as DeFINE computes
them (float precision, :mod:`stages.common.define.scoring`), from the end frame the page reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.collect.plan import TrialSpec
from stages.collect.settings import StudySettings
from stages.common.define.scoring import final_distance, float_duration, path_length, release_score

__all__ = ["Refused", "TrialRecord", "check_trial"]

BODY_RADIUS = 0.3
_SPEED_SLACK = 1.15  # float rounding of the logged positions and the page's own float maths
_STEP_SLACK_M = 0.02
_START_TOLERANCE_M = 0.01
_TIME_SLACK_S = 0.5
_MAX_HZ = 500.0


class Refused(Exception):  # noqa: N818  (an HTTP refusal, not a program error)
    """A request the server refuses: HTTP ``status`` and a one-line ``reason`` for the page."""

    def __init__(self, status: int, reason: str) -> None:
        super().__init__(reason)
        self.status = status
        self.reason = reason


@dataclass(frozen=True)
class TrialRecord:
    """A checked trial: the logged frames, the end frame and DeFINE's results."""

    spec: TrialSpec
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    yaw: np.ndarray
    sound: np.ndarray
    end_time: float
    end_x: float
    end_z: float
    distance: float
    score: float

    @property
    def start_time(self) -> float:
        """The trial's ``start_time``: the time of row 0."""
        return float(self.t[0])

    @property
    def duration(self) -> float:
        """DeFINE's ``time`` column."""
        return float_duration(self.start_time, self.end_time)

    @property
    def path_length(self) -> float:
        """DeFINE's ``path_length`` over the logged frames."""
        return path_length(self.x, self.z)


def _series(frames: dict[str, Any]) -> tuple[np.ndarray, ...]:
    arrays = tuple(np.asarray(frames[k], dtype=np.float64) for k in ("t", "x", "z", "yaw"))
    if len({a.size for a in arrays}) != 1:
        raise Refused(422, "frames: t, x, z and yaw must have the same length")
    if not all(np.isfinite(a).all() for a in arrays):
        raise Refused(422, "frames: every value must be a finite number")
    return arrays


def _check_times(t: np.ndarray, end_t: float, spec: TrialSpec, limit: float, after: float) -> None:
    if t[0] < after:
        raise Refused(422, f"trial {spec.trial_num}: starts at {t[0]:.4f} s, before the previous trial ended")
    if t.size > 1 and not (np.diff(t) > 0).all():
        raise Refused(422, f"trial {spec.trial_num}: frame times must increase strictly")
    if not t[-1] < end_t <= t[0] + limit + _TIME_SLACK_S:
        raise Refused(
            422, f"trial {spec.trial_num}: end time {end_t:.4f} s outside the trial and its time limit"
        )
    if t.size > (end_t - t[0]) * _MAX_HZ + 2:
        raise Refused(422, f"trial {spec.trial_num}: more frames than {_MAX_HZ:.0f} per second")


def _check_motion(
    frames: tuple[np.ndarray, np.ndarray, np.ndarray],
    end: tuple[float, float, float],
    spec: TrialSpec,
    st: StudySettings,
) -> None:
    t, x, z = frames
    if math.hypot(x[0] - spec.start[0], z[0] - spec.start[1]) > _START_TOLERANCE_M:
        raise Refused(422, f"trial {spec.trial_num}: row 0 is not at the trial's start {spec.start[:2]}")
    tt, xx, zz = np.append(t, end[0]), np.append(x, end[1]), np.append(z, end[2])
    vmax = float(st.environment.get("max_forward_speed", 2))
    steps = np.hypot(np.diff(xx), np.diff(zz))
    allowed = vmax * np.diff(tt) * _SPEED_SLACK + _STEP_SLACK_M
    if (steps > allowed).any():
        k = int(np.argmax(steps > allowed))
        raise Refused(422, f"trial {spec.trial_num}: frame {k + 1} moves faster than {vmax:g} m/s")
    if spec.walls:
        half_x, half_z = st.room_half
        lim_x, lim_z = half_x - BODY_RADIUS + _STEP_SLACK_M, half_z - BODY_RADIUS + _STEP_SLACK_M
        if (np.abs(xx) > lim_x).any() or (np.abs(zz) > lim_z).any():
            raise Refused(422, f"trial {spec.trial_num}: a position lies beyond the walls")
    elif (np.abs(xx) > 1000).any() or (np.abs(zz) > 1000).any():
        raise Refused(422, f"trial {spec.trial_num}: a position lies more than 1 km away")


def check_trial(body: dict[str, Any], spec: TrialSpec, st: StudySettings, after: float) -> TrialRecord:
    """Check ``body`` (already schema-valid) for ``spec``; raise :class:`Refused` (422) with the reason."""
    t, x, z, yaw = _series(body["frames"])
    t = np.round(t, 4)  # DeFINE's logs hold at most 4 decimals; results are computed from what is logged
    end = body["end"]
    end_t, end_x, end_z = round(float(end["t"]), 4), float(end["x"]), float(end["z"])
    if not all(math.isfinite(v) for v in (end_t, end_x, end_z)):
        raise Refused(422, "end: t, x and z must be finite numbers")
    _check_times(t, end_t, spec, st.trial_time, after)
    _check_motion((t, x, z), (end_t, end_x, end_z), spec, st)
    if ((yaw < 0) | (yaw >= 360)).any():
        raise Refused(422, f"trial {spec.trial_num}: yaw must lie in [0, 360) degrees")
    sound = np.asarray(body["frames"].get("sound", [False] * t.size), dtype=bool)
    if sound.size != t.size:
        raise Refused(422, "frames: sound must have one value per frame")
    deadzone = float(st.score.get("distance_deadzone", 0) or 0)
    distance = final_distance(end_x, end_z, st.goals, spec.active_goal, deadzone)
    duration = float_duration(float(t[0]), end_t)
    score = release_score(duration, distance, st.score)
    return TrialRecord(spec, t, x, z, yaw, sound, end_t, end_x, end_z, distance, score)
