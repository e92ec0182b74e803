"""Settings key versions, the active-goal resolution and the fly reconstruction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stages.ingest.goals import resolve_goal
from stages.ingest.parse import RejectedFile, parse_settings, parse_trial_results
from stages.ingest.settings import normalise_settings
from stages.ingest.stimulus import fly_spec, reconstruct_fly

ENV = {
    "room_size": [10, 4, 10],
    "fly_training_radius": 0.75,
    "fly_test_radius": 1.5,
    "fly_speed": 1,
    "fly_min_height": 0.75,
    "fly_max_height": 1.25,
    "remove_walls_for_test": True,
}
GOALS = ((3.0, -4.0), (-4.0, 3.0))


@pytest.mark.parametrize(
    ("keys", "used"),
    [
        ({"n_practice_trials": 5, "n_main_trials": 7}, ("n_practice_trials", "n_main_trials")),
        ({"n_training_trials": 5, "n_testing_trials": 7}, ("n_training_trials", "n_testing_trials")),
    ],
)
def test_old_and_new_trial_count_keys(keys: dict[str, int], used: tuple[str, str]) -> None:
    s = normalise_settings({**keys, "end_1": [3, -4], "end_2": [-4, 3], "start_1": [-4.5, -4.5, 45]}, ENV)
    assert (s.n_training, s.n_testing, s.keys_used) == (5, 7, used)
    assert s.goals == GOALS and s.starts == ((-4.5, -4.5, 45.0),)
    assert s.fly_height == 1.0 and s.room_size == (10.0, 4.0, 10.0)


def test_define_number_typo_and_bom_are_read() -> None:
    assert parse_settings(b'\xef\xbb\xbf{"distance_deadzone": 0.3f, "x": [1f]}') == {
        "distance_deadzone": 0.3,
        "x": [1],
    }
    assert parse_settings(b"{not json") is None
    assert parse_settings(b"[" * 100_000) is None  # deep nesting is refused, not a crash
    assert parse_settings(None) is None


@pytest.mark.parametrize(
    ("scenario", "environment", "reason"),
    [
        (None, ENV, "scenarioSettings.json missing"),
        ({"end_1": [1, 2]}, None, "environmentSettings.json missing"),
        ({"n_main_trials": 3}, ENV, "no goal end_1"),
        ({"end_1": [1, 2]}, {"room_size": [10, 4]}, "no valid room_size"),
    ],
)
def test_missing_settings_reject_the_session(scenario: object, environment: object, reason: str) -> None:
    with pytest.raises(RejectedFile, match=reason):
        normalise_settings(scenario, environment)  # type: ignore[arg-type]


def test_trial_results_with_and_without_scoring_method() -> None:
    old = b"trial_num,block_num,distance\r\n1,1,0.5\r\n2,2,1.5\r\nbroken\r\n"
    new = b"trial_num,block_num,distance,scoring_method\n1,1,0.5,Method 1\n"
    assert parse_trial_results(old) == {
        1: {"trial_num": "1", "block_num": "1", "distance": "0.5"},
        2: {"trial_num": "2", "block_num": "2", "distance": "1.5"},
    }
    assert parse_trial_results(new)[1]["scoring_method"] == "Method 1"  # type: ignore[index]
    assert parse_trial_results(None) is None
    assert parse_trial_results(b"") is None


def test_goal_resolved_from_distance() -> None:
    last = (-3.34, 5.87)  # the sample's trial 10
    r = resolve_goal(GOALS, last, 2.9657, 0.25)
    assert (r.index, r.method) == (1, "distance_match")
    assert r.error_m == pytest.approx(abs(math.hypot(-3.34 + 4, 5.87 - 3) - 2.9657), abs=1e-6)
    assert r.goal(GOALS) == (-4.0, 3.0)


def test_goal_ambiguous_unresolved_and_single() -> None:
    assert resolve_goal(GOALS, (-0.5, -0.5), math.hypot(3.5, 3.5), 0.25).method == "ambiguous"
    assert resolve_goal(GOALS, (0.0, 0.0), 20.0, 0.25).method == "unresolved"
    assert resolve_goal(GOALS, (0.0, 0.0), None, 0.25) == resolve_goal(GOALS, (0.0, 0.0), float("nan"), 0.25)
    single = resolve_goal(GOALS[:1], (3.0, -3.0), None, 0.25)
    assert (single.index, single.method, single.error_m) == (0, "single_goal", None)


def test_fly_follows_the_define_formula() -> None:
    """Without the jitter keys: the nominal circle at the nominal height; unknown centre or radius: NaN."""
    t = np.array([1767.109, 1767.2, 1768.109, 1790.0])
    settings = normalise_settings({"end_1": [3, -4]}, ENV)
    fly = reconstruct_fly(t, (3.0, -4.0), fly_spec(settings, 1.5), ("scenario1", 1, 6, 0))
    assert np.allclose(fly.xy[:, 0], 3.0 + 1.5 * np.cos(t)) and np.allclose(
        fly.xy[:, 1], -4.0 + 1.5 * np.sin(t)
    )
    assert np.all(fly.height == 1.0)
    assert np.isnan(reconstruct_fly(t, None, fly_spec(settings, 1.5), ("scenario1", 1, 6, 0)).xy).all()
    assert fly_spec(settings, None) is None
    assert np.isnan(reconstruct_fly(t, (0.0, 0.0), None, ("scenario1", 1, 6, 0)).xy).all()


def test_fly_jitter_is_seeded_by_the_trial_not_the_run() -> None:
    env = ENV | {"fly_offset": 0.5, "fly_offset_step_size": 0.005}
    settings = normalise_settings({"end_1": [3, -4]}, env)
    spec = fly_spec(settings, 0.75)
    assert spec is not None and (spec.offset, spec.step, spec.min_height, spec.max_height) == (
        0.5,
        0.005,
        0.75,
        1.25,
    )
    t = 1767.109 + np.arange(0.0, 8.0, 0.01)
    one = reconstruct_fly(t, (3.0, -4.0), spec, ("scenario1", 1, 6, 0))
    again = reconstruct_fly(t, (3.0, -4.0), spec, ("scenario1", 1, 6, 0))
    other = reconstruct_fly(t, (3.0, -4.0), spec, ("scenario1", 1, 7, 0))
    np.testing.assert_array_equal(one.xy, again.xy)
    radius = np.hypot(one.xy[:, 0] - 3.0, one.xy[:, 1] + 4.0)
    assert np.all((radius >= 0.25 - 1e-9) & (radius <= 1.25 + 1e-9)) and np.ptp(radius) > 0.1
    assert np.all((one.height >= 0.75) & (one.height <= 1.25)) and np.ptp(one.height) > 0.05
    assert np.abs(one.xy - other.xy).max() > 0.05
    # absurd settings or spans are not reconstructable: NaN rows, never an exception or a hang
    long = reconstruct_fly(np.array([0.0, 1e8]), (3.0, -4.0), spec, ("scenario1", 1, 6, 0))
    assert np.isnan(long.xy).all()
    for absurd in ({"fly_offset": 1e308}, {"fly_offset_step_size": 1e308}):
        assert fly_spec(normalise_settings({"end_1": [3, -4]}, env | absurd), 0.75) is None
    huge_step = fly_spec(normalise_settings({"end_1": [3, -4]}, env | {"fly_offset_step_size": 900.0}), 0.75)
    jumpy = reconstruct_fly(t, (3.0, -4.0), huge_step, ("scenario1", 1, 6, 0))
    assert np.isfinite(jumpy.xy).all()
    # unusable heights keep the fly, at the nominal height (0 when even that overflows)
    high = fly_spec(normalise_settings({"end_1": [3, -4]}, env | {"fly_max_height": 1e308}), 0.75)
    assert high is not None and high.min_height == high.max_height == 0.0
