"""A session's settings, normalised across DeFINE's key-name versions.

Trial counts are ``n_practice_trials``/``n_main_trials`` in older builds and
``n_training_trials``/``n_testing_trials`` in the release build. Goals are ``end_N`` (``[x, z]``), starts
``start_N`` (``[x, z, rot_y]``), numbered from 1 without gaps. Environment keys (fly radii and speed, room
size, wall removal, one active goal in the test block, the fly's jitter ``fly_offset`` /
``fly_offset_step_size`` / ``fly_min_height`` / ``fly_max_height``) are the same in every build seen so far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from stages.ingest.parse import RejectedFile

__all__ = ["SessionSettings", "normalise_settings"]

_TRAINING_KEYS = ("n_training_trials", "n_practice_trials")
_TESTING_KEYS = ("n_testing_trials", "n_main_trials")


@dataclass(frozen=True)
class SessionSettings:
    """The settings ingest needs; ``keys_used`` names the key variants read (for the report)."""

    n_training: int
    n_testing: int
    trial_time_s: float | None
    goals: tuple[tuple[float, float], ...]
    starts: tuple[tuple[float, float, float], ...]
    room_size: tuple[float, float, float]
    remove_walls_for_test: bool
    fly_training_radius: float | None
    fly_test_radius: float | None
    fly_speed: float | None
    fly_height: float | None
    keys_used: tuple[str, ...]
    fly_offset: float | None = None
    fly_offset_step: float | None = None
    fly_min_height: float | None = None
    fly_max_height: float | None = None
    one_active_goal_in_test: bool = False


def _finite(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(value) else None


def _nonnegative(value: Any) -> float | None:
    number = _finite(value)
    return number if number is not None and number >= 0 else None


def _count(scenario: dict[str, Any], keys: tuple[str, ...], used: list[str]) -> int | None:
    for key in keys:
        value = scenario.get(key)
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 10_000:
            used.append(key)
            return value
    return None


def _points(scenario: dict[str, Any], prefix: str, size: int) -> list[tuple[float, ...]]:
    points = []
    for n in range(1, 1000):
        value = scenario.get(f"{prefix}{n}")
        if not isinstance(value, list) or len(value) < size:
            break
        coords = [_finite(v) for v in value[:size]]
        if any(c is None or abs(c) > 1000 for c in coords):
            break
        points.append(tuple(float(c) for c in coords))  # type: ignore[arg-type]
    return points


def normalise_settings(
    scenario: dict[str, Any] | None, environment: dict[str, Any] | None
) -> SessionSettings:
    """Normalise ``scenarioSettings.json`` and ``environmentSettings.json``; raise :class:`RejectedFile`
    (for the whole session) when the goals or the environment are missing."""
    if scenario is None:
        raise RejectedFile("scenarioSettings.json missing or unreadable: goals unknown")
    if environment is None:
        raise RejectedFile("environmentSettings.json missing or unreadable: room and fly unknown")
    used: list[str] = []
    n_training = _count(scenario, _TRAINING_KEYS, used)
    n_testing = _count(scenario, _TESTING_KEYS, used)
    goals = _points(scenario, "end_", 2)
    if not goals:
        raise RejectedFile("scenarioSettings.json has no goal end_1")
    room = environment.get("room_size")
    room_size = [_finite(v) for v in room] if isinstance(room, list) and len(room) == 3 else [None]
    if any(v is None or v <= 0 for v in room_size):
        raise RejectedFile("environmentSettings.json has no valid room_size")
    low, high = _finite(environment.get("fly_min_height")), _finite(environment.get("fly_max_height"))
    radii = (_finite(environment.get("fly_training_radius")), _finite(environment.get("fly_test_radius")))
    return SessionSettings(
        n_training=n_training if n_training is not None else -1,
        n_testing=n_testing if n_testing is not None else -1,
        trial_time_s=_finite(scenario.get("trial_time")),
        goals=tuple((g[0], g[1]) for g in goals),
        starts=tuple((s[0], s[1], s[2]) for s in _points(scenario, "start_", 3)),
        room_size=(room_size[0], room_size[1], room_size[2]),  # type: ignore[arg-type]
        remove_walls_for_test=environment.get("remove_walls_for_test") is True,
        fly_training_radius=radii[0] if radii[0] is not None and radii[0] >= 0 else None,
        fly_test_radius=radii[1] if radii[1] is not None and radii[1] >= 0 else None,
        fly_speed=_finite(environment.get("fly_speed")),
        fly_height=_finite((low + high) / 2.0) if low is not None and high is not None else None,
        keys_used=tuple(used),
        fly_offset=_nonnegative(environment.get("fly_offset")),
        fly_offset_step=_nonnegative(environment.get("fly_offset_step_size")),
        fly_min_height=low,
        fly_max_height=high,
        one_active_goal_in_test=environment.get("one_active_goal_in_test") is True,
    )
