"""DeFINE's settings as a session folder holds them, for each build, and the random-goal scenarios.

Key names and order follow DeFINE: the release build's ``StreamingAssets`` files (``Scenario/scenario1.json``,
``Environment/default.json``, ``Scoring/Method N.json``, ``Locomotion/keyboard.json``) and, for the legacy
build, the copies in the published example session (``n_practice_trials``/``n_main_trials`` and the score
coefficients ``time_coeff``/``distance_coeff`` inside the scenario). Dicts keep DeFINE's key order, which is
the order MiniJSON writes them in.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "FORMS_URL",
    "SCORE_METHODS",
    "SessionSettings",
    "environment_settings",
    "locomotion_settings",
    "random_layout",
    "room_width",
    "scenario_settings",
]

FORMS_URL = "https://forms.gle/Qydp8hqjQb8WLAxa6"

#: DeFINE's ``Scoring/Method N.json`` as a session copy holds them. Method 3's file says
#: ``"distance_deadzone": 0.3f``, which MiniJSON cannot parse as a number and reads as 0.
SCORE_METHODS: dict[str, dict[str, Any]] = {
    name: {
        "keyword": keyword,
        "score_time": 10,
        "speed_coeff": speed,
        "acc_coeff": acc,
        "alpha_t": alpha_t,
        "alpha_d": alpha_d,
        "round_score": True,
        "scaling_factor": scaling,
        "fake_scoreboard": True,
        "distance_deadzone": 0,
    }
    for name, keyword, speed, acc, alpha_t, alpha_d, scaling in (
        ("Method 1", "speed", -2, 6.2, -0.05, 0.2, 300),
        ("Method 2", "accuracy", 0.5, 3.4, 0.2, 1, 300),
        ("Method 3", "none", 0.01, 0.2, 0.2, 1, 1000),
    )
}

#: DeFINE scenario1: one start, two goals (x, z in metres; start heading in degrees).
SCENARIO1_STARTS: tuple[tuple[float, float, float], ...] = ((-4.5, -4.5, 45),)
SCENARIO1_GOALS: tuple[tuple[float, float], ...] = ((3, -4), (-4, 3))


@dataclass(frozen=True)
class SessionSettings:
    """The four (legacy: three) settings dicts of one session, and the layout they describe."""

    scenario: dict[str, Any]
    environment: dict[str, Any]
    locomotion: dict[str, Any]
    score: dict[str, Any] | None
    starts: tuple[tuple[float, float, float], ...]
    goals: tuple[tuple[float, float], ...]


def _num(value: float) -> float | int:
    """A value as DeFINE's JSON holds it: integral numbers are written without a decimal point."""
    return int(value) if float(value).is_integer() else float(value)


def scenario_settings(
    build: str,
    n_training: int,
    n_testing: int,
    starts: tuple[tuple[float, float, float], ...],
    goals: tuple[tuple[float, float], ...],
) -> dict[str, Any]:
    """``scenarioSettings.json`` of a session (``build`` is ``legacy`` or ``release``)."""
    if build == "legacy":
        head: dict[str, Any] = {
            "n_practice_trials": n_training,
            "n_main_trials": n_testing,
            "trial_time": 120,
            "distance_deadzone": 0,
            "time_coeff": 0.01,
            "distance_coeff": 0.2,
        }
    else:
        head = {"n_training_trials": n_training, "n_testing_trials": n_testing, "trial_time": 120}
    head |= {
        "use_start_blocks_in_training": True,
        "use_start_blocks_in_testing": False,
        "use_start_icons_in_training": False,
        "use_start_icons_in_testing": False,
    }
    for i, start in enumerate(starts, 1):
        head[f"start_{i}"] = [_num(v) for v in start]
    for i, goal in enumerate(goals, 1):
        head[f"end_{i}"] = [_num(v) for v in goal]
    return head


def environment_settings(build: str, fog_in_test: bool, room_m: float = 10.0) -> dict[str, Any]:
    """``environmentSettings.json``: the release build's ``default.json``, or the legacy session copy, for a
    square room ``room_m`` wide (DeFINE's ``room_size`` ``[width, height, depth]``; its files say 10 m)."""
    env: dict[str, Any] = {
        "remove_walls_for_test": True,
        "use_fog_in_test": fog_in_test,
        "hide_inactive_starts": True,
        "one_active_goal_in_test": True,
    }
    if build == "release":
        env["texture_style"] = "default"
    env |= {
        "fly_test_radius": 1.5,
        "fly_training_radius": 0.75,
        "fly_speed": 1,
        "fly_offset": 0.5,
        "fly_min_height": 0.75,
        "fly_max_height": 1.25,
        "fly_offset_step_size": 0.005,
        "room_size": [_num(room_m), 4, _num(room_m)],
    }
    if build == "release":
        env |= {
            "highscore_retain": True,
            "max_forward_speed": 2,
            "block_forms": [FORMS_URL],
            "enable_mouse_for_forms": False,
        }
    return env


def locomotion_settings() -> dict[str, Any]:
    """``locomotionSettings.json`` for DeFINE's keyboard locomotion."""
    return {"locomotion": "keyboard", "speed": 3, "rotation_speed": 85}


def room_width(rng: np.random.Generator, low: float, high: float) -> float:
    """A square room's width drawn uniformly from ``[low, high]`` metres, on a 0.5 m grid."""
    return float(min(high, max(low, 0.5 * round(float(rng.uniform(low, high)) * 2.0))))


def random_layout(
    rng: np.random.Generator, half: float = 5.0
) -> tuple[tuple[tuple[float, float, float], ...], tuple[tuple[float, float], ...]]:
    """Starts and goals an experimenter might type into a custom scenario file for a room ``2 half`` wide.

    One or two goals anywhere inside the room (at least 1 m from the walls, ``min(4, 0.9 half)`` m apart,
    0.1 m grid), one or two starts near a wall facing roughly into the room (heading on a 5 degree grid),
    each start at least ``min(3.5, half)`` m from every goal (4 m and 3.5 m in a 10 m room).
    """
    apart, away = min(4.0, 0.9 * half), min(3.5, half)
    n_goals = int(rng.choice([1, 2], p=[0.35, 0.65]))  # drawn once: retries favour no count
    n_starts = int(rng.choice([1, 2], p=[0.6, 0.4]))
    while True:
        goals = [tuple(np.round(rng.uniform(-half + 1.0, half - 1.0, 2), 1)) for _ in range(n_goals)]
        if n_goals == 2 and np.hypot(*(np.subtract(goals[0], goals[1]))) < apart:
            continue
        starts = []
        for _ in range(n_starts):
            side = rng.uniform(-half + 0.5, half - 0.5)
            edge = rng.choice([-1.0, 1.0]) * rng.uniform(half - 0.9, half - 0.5)
            x, z = (side, edge) if rng.random() < 0.5 else (edge, side)
            into = np.degrees(np.arctan2(-x, -z)) + rng.normal(0.0, 25.0)
            starts.append((round(float(x), 1), round(float(z), 1), float(5 * round(into / 5) % 360)))
        far = all(np.hypot(s[0] - g[0], s[1] - g[1]) >= away for s in starts for g in goals)
        if far:
            goal_t = tuple((float(g[0]), float(g[1])) for g in goals)
            return tuple(starts), goal_t
