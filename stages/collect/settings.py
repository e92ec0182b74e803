"""DeFINE's settings for a study, read from its ``StreamingAssets`` files as DeFINE reads them.

Key names vary between DeFINE versions (``n_training_trials``/``n_testing_trials`` or
``n_practice_trials``/``n_main_trials``); goals are ``end_N`` (``[x, z]``), starts ``start_N``
(``[x, z, rot_y]``), numbered from 1. The session copies are the files as parsed (MiniJSON re-serialises
them), with the trial counts replaced when ``--trials-per-block`` overrides them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stages.collect.errors import CollectConfigError, SettingsFileError
from stages.common.define.format import parse_minijson

__all__ = ["BROWSER_LOCOMOTION", "StudySettings", "load_settings"]

#: The locomotion types a browser can drive (DeFINE's others need a headset or trackers).
BROWSER_LOCOMOTION = ("keyboard",)
_TRAINING_KEYS = ("n_training_trials", "n_practice_trials")
_TESTING_KEYS = ("n_testing_trials", "n_main_trials")
_MAX_SETTINGS_BYTES = 1 << 20


@dataclass(frozen=True)
class StudySettings:
    """The four settings dicts as a session folder holds them, and what the task needs from them."""

    experiment: str
    scenario: dict[str, Any]
    environment: dict[str, Any]
    locomotion: dict[str, Any]
    score: dict[str, Any]
    n_training: int
    n_testing: int
    trial_time: float
    starts: tuple[tuple[float, float, float], ...]
    goals: tuple[tuple[float, float], ...]

    @property
    def room_half(self) -> tuple[float, float]:
        """Half the room's extent along x and along z, in metres."""
        size = self.environment["room_size"]
        return float(size[0]) / 2.0, float(size[2]) / 2.0

    def page_config(self) -> dict[str, Any]:
        """What the page needs to build the room and run the blocks (never the active goals)."""
        env, loco = self.environment, self.locomotion
        return {
            "experiment": self.experiment,
            "n_training": self.n_training,
            "n_testing": self.n_testing,
            "trial_time": self.trial_time,
            "goals": [list(g) for g in self.goals],
            "room_size": [float(v) for v in env["room_size"]],
            "remove_walls_for_test": env.get("remove_walls_for_test") is True,
            "one_active_goal_in_test": env.get("one_active_goal_in_test") is True,
            "use_fog_in_test": env.get("use_fog_in_test") is True,
            "fly": {k: float(env[k]) for k in _FLY_KEYS},
            "use_start_blocks_in_training": self.scenario.get("use_start_blocks_in_training") is True,
            "use_start_blocks_in_testing": self.scenario.get("use_start_blocks_in_testing") is True,
            "locomotion": {
                "speed": float(loco.get("speed", 3)),
                "rotation_speed": float(loco.get("rotation_speed", 85)),
                "max_forward_speed": float(env.get("max_forward_speed", 2)),
            },
            "score": {
                "keyword": self.score.get("keyword"),
                "round_score": self.score.get("round_score") is True,
            },
        }


_FLY_KEYS = (
    "fly_training_radius",
    "fly_test_radius",
    "fly_speed",
    "fly_offset",
    "fly_min_height",
    "fly_max_height",
    "fly_offset_step_size",
)
_SCORE_KEYS = ("speed_coeff", "acc_coeff", "alpha_t", "alpha_d", "scaling_factor")


def _read(path: Path) -> dict[str, Any]:
    try:
        data = path.read_bytes()
    except OSError as err:
        msg = f"{path}: cannot read DeFINE settings ({err.strerror or err}); check --settings and the name"
        raise SettingsFileError(msg) from err
    if len(data) > _MAX_SETTINGS_BYTES:
        msg = f"{path}: {len(data)} bytes, too large for a DeFINE settings file"
        raise SettingsFileError(msg)
    try:
        value = parse_minijson(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        msg = f"{path}: not a DeFINE settings file (JSON): {err}"
        raise SettingsFileError(msg) from err
    if not isinstance(value, dict):
        msg = f"{path}: a DeFINE settings file holds a JSON object, found {type(value).__name__}"
        raise SettingsFileError(msg)
    return value


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return None
    return float(value)


def _points(scenario: dict[str, Any], prefix: str, size: int, path: Path) -> list[tuple[float, ...]]:
    points = []
    for n in range(1, 1000):
        value = scenario.get(f"{prefix}{n}")
        if value is None:
            break
        coords = [_number(v) for v in value[:size]] if isinstance(value, list) and len(value) >= size else []
        if len(coords) != size or any(c is None or abs(c) > 1000 for c in coords):
            msg = f"{path}: {prefix}{n} must be a list of {size} finite numbers, found {value!r}"
            raise SettingsFileError(msg)
        points.append(tuple(float(c) for c in coords if c is not None))
    return points


def _count(
    scenario: dict[str, Any], keys: tuple[str, ...], override: int | None, path: Path
) -> tuple[str, int]:
    for key in keys:
        value = scenario.get(key)
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 10_000:
            return key, value if override is None else override
    msg = f"{path}: no trial count ({' or '.join(keys)})"
    raise SettingsFileError(msg)


def _check_environment(env: dict[str, Any], path: Path) -> None:
    room = env.get("room_size")
    sizes = [_number(v) for v in room] if isinstance(room, list) and len(room) == 3 else [None]
    if any(v is None or not 1.0 <= v <= 200.0 for v in sizes):
        msg = f"{path}: room_size must be three numbers between 1 and 200 m, found {room!r}"
        raise SettingsFileError(msg)
    bad = [k for k in _FLY_KEYS if _number(env.get(k)) is None]
    if bad:
        msg = f"{path}: missing or non-numeric {', '.join(bad)}"
        raise SettingsFileError(msg)


def _scenario(folder: Path, name: str, override: int | None) -> tuple[dict[str, Any], int, int, float]:
    path = folder / "Scenario" / f"{name}.json"
    scenario = _read(path)
    training_key, n_training = _count(scenario, _TRAINING_KEYS, override, path)
    testing_key, n_testing = _count(scenario, _TESTING_KEYS, override, path)
    trial_time = _number(scenario.get("trial_time"))
    if trial_time is None or not 1.0 <= trial_time <= 3600.0:
        msg = f"{path}: trial_time must be between 1 and 3600 s, found {scenario.get('trial_time')!r}"
        raise SettingsFileError(msg)
    if n_training + n_testing == 0:
        msg = f"{path}: both blocks have 0 trials"
        raise SettingsFileError(msg)
    scenario = {**scenario, training_key: n_training, testing_key: n_testing}
    return scenario, n_training, n_testing, trial_time


def load_settings(
    folder: Path,
    *,
    scenario: str,
    environment: str,
    locomotion: str,
    scoring: str,
    trials_per_block: int | None,
) -> StudySettings:
    """Read and check one study's settings (raise :class:`SettingsFileError` naming the file)."""
    folder = Path(folder)
    if locomotion not in BROWSER_LOCOMOTION:
        msg = f"--locomotion {locomotion!r}: a browser drives only {', '.join(BROWSER_LOCOMOTION)} locomotion"
        raise CollectConfigError(msg)
    for label, name in (("scenario", scenario), ("environment", environment), ("scoring", scoring)):
        if not name or "/" in name or "\\" in name or name.startswith("."):
            msg = f"--{label} {name!r}: a settings file name, not a path"
            raise CollectConfigError(msg)
    scen, n_training, n_testing, trial_time = _scenario(folder, scenario, trials_per_block)
    scen_path = folder / "Scenario" / f"{scenario}.json"
    goals = _points(scen, "end_", 2, scen_path)
    starts = _points(scen, "start_", 3, scen_path)
    if not goals or not starts:
        msg = f"{scen_path}: needs at least start_1 and end_1"
        raise SettingsFileError(msg)
    env_path = folder / "Environment" / f"{environment}.json"
    env = _read(env_path)
    _check_environment(env, env_path)
    loco = _read(folder / "Locomotion" / f"{locomotion}.json")
    score_path = folder / "Scoring" / f"{scoring}.json"
    score = _read(score_path)
    missing = [k for k in (*_SCORE_KEYS, "keyword") if k not in score]
    if missing or any(_number(score[k]) is None for k in _SCORE_KEYS):
        msg = f"{score_path}: missing or non-numeric {', '.join(missing or _SCORE_KEYS)}"
        raise SettingsFileError(msg)
    return StudySettings(
        experiment=f"{scenario}_{locomotion}",
        scenario=scen,
        environment=env,
        locomotion=loco,
        score=score,
        n_training=n_training,
        n_testing=n_testing,
        trial_time=trial_time,
        starts=tuple((s[0], s[1], s[2]) for s in starts),
        goals=tuple((g[0], g[1]) for g in goals),
    )
