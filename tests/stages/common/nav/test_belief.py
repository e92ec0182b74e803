"""The observer's cue: Kasa's fit against a brute-force least squares, causality, fallbacks."""

from __future__ import annotations

import numpy as np
import pytest

from schemas.errors import ConfigError
from stages.common.nav.belief import CUE_POINTS, CueSpec, cue_at, cue_track, observe


def _circle(t: np.ndarray, centre: tuple[float, float], radius: float, speed: float) -> np.ndarray:
    return np.asarray(centre) + radius * np.c_[np.cos(speed * t), np.sin(speed * t)]


def _kasa(points: np.ndarray) -> np.ndarray:
    a = np.c_[points, np.ones(len(points))]
    d, e, _ = np.linalg.lstsq(a, -(points**2).sum(axis=1), rcond=None)[0]
    return np.array([-d / 2, -e / 2])


@pytest.fixture
def noisy() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0, 12, 400))
    return t, _circle(t, (2.0, -3.5), 1.5, 0.7) + rng.normal(0, 0.08, (400, 2))


def test_centre_is_the_least_squares_circle_of_the_samples_seen(noisy: tuple) -> None:
    t, xy = noisy
    queries = np.array([3.0, 6.0, 9.0, 12.0])
    cue = cue_track(observe(t, xy), queries)
    for row, q in enumerate(queries):
        seen = xy[t <= q]
        assert cue.scalar("fitted")[row] == 1
        np.testing.assert_allclose(cue.point("centre")[row], _kasa(seen), atol=1e-9)
        np.testing.assert_allclose(cue.point("mean")[row], seen.mean(axis=0), atol=1e-12)
        np.testing.assert_array_equal(cue.point("latest")[row], seen[-1])


def test_no_value_depends_on_a_later_sample(noisy: tuple) -> None:
    t, xy = noisy
    changed = xy.copy()
    changed[t > 5.0] += 3.0  # a different future
    before = cue_track(observe(t, xy), np.linspace(0, 5, 11))
    after = cue_track(observe(t, changed), np.linspace(0, 5, 11))
    np.testing.assert_array_equal(before.points, after.points)
    np.testing.assert_array_equal(before.scalars, after.scalars)


def test_a_short_arc_falls_back_to_the_mean_and_nothing_seen_is_nan() -> None:
    t = np.linspace(0, 0.5, 20)
    xy = _circle(t, (0.0, 0.0), 1.5, 0.8)
    cue = cue_track(observe(t, xy), [-1.0, 0.5])
    assert np.all(np.isnan(cue.points[0])) and np.all(cue.scalars[0] == 0)
    assert cue.scalar("fitted")[1] == 0
    np.testing.assert_allclose(cue.point("centre")[1], xy.mean(axis=0))


def test_unseen_samples_are_not_observed() -> None:
    t = np.linspace(0, 10, 200)
    xy = _circle(t, (1.0, 1.0), 0.75, 1.0)
    visible = t < 4
    xy_nan = xy.copy()
    xy_nan[50] = np.nan
    track = observe(t, xy_nan, visible)
    assert len(track) == int(visible.sum()) - 1
    late = cue_at(track, 10.0)
    np.testing.assert_array_equal(late.point("latest")[0], xy[visible][-1])
    assert late.points.shape == (1, len(CUE_POINTS), 2)


def test_spread_of_a_full_circle_is_radius_over_root_two() -> None:
    t = np.linspace(0, 2 * np.pi, 2001)[:-1]
    cue = cue_at(observe(t, _circle(t, (0, 0), 2.0, 1.0)), 10.0)
    assert cue.scalar("spread_m")[0] == pytest.approx(2.0 / np.sqrt(2), rel=1e-6)


def test_spec_round_trips_and_refuses_nonsense() -> None:
    spec = CueSpec(min_points=5, min_spread_m=0.2, max_radius_m=4.0)
    assert CueSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(ConfigError, match="min_points"):
        CueSpec(min_points=2)
    with pytest.raises(ConfigError, match="non-decreasing"):
        observe(np.array([1.0, 0.0]), np.zeros((2, 2)))
