"""The fly's motion: DeFINE's circle plus a bounded, seeded radial and height walk, one for all callers."""

from __future__ import annotations

import numpy as np
import pytest

from schemas.errors import ConfigError
from stages.common.nav.stimulus import FIXED_DT, FlySpec, fly_path, fly_seed, fly_track

SPEC = FlySpec(radius=0.75, speed=1.0, offset=0.5, step=0.005, min_height=0.75, max_height=1.25)
T0 = 1767.109
TIMES = T0 + np.arange(0.0, 30.0, 0.0083)


def test_zero_offset_is_the_nominal_circle() -> None:
    for spec in (FlySpec(0.75, 1.0, 0.0, 0.005, 0.75, 1.25), FlySpec(1.5, 0.7, 0.5, 0.0, 1.0, 1.0)):
        track = fly_track(TIMES, T0, (3.0, -4.0), spec, seed=7)
        nominal = np.column_stack(
            (3.0 + spec.radius * np.cos(spec.speed * TIMES), -4.0 + spec.radius * np.sin(spec.speed * TIMES))
        )
        np.testing.assert_allclose(track.xy, nominal, atol=1e-12)
        assert np.all(track.offset == 0.0)


def test_jitter_is_bounded_moves_at_defines_step_and_explores_its_range() -> None:
    track = fly_track(TIMES, T0, (3.0, -4.0), SPEC, seed=fly_seed("scenario1", 1, 4, 0, T0))
    radius = np.hypot(track.xy[:, 0] - 3.0, track.xy[:, 1] + 4.0)
    np.testing.assert_allclose(radius, SPEC.radius + track.offset, atol=1e-12)
    assert np.all(np.abs(track.offset) <= SPEC.offset + 1e-12)
    assert np.all((track.height >= SPEC.min_height - 1e-12) & (track.height <= SPEC.max_height + 1e-12))
    # at most one step per fixed update (0.25 m/s), and it really wanders over most of its range in 30 s
    rate = np.abs(np.diff(track.offset)) / np.maximum(np.diff(TIMES), FIXED_DT)
    assert rate.max() <= SPEC.step / FIXED_DT * 1.0001
    assert np.ptp(track.offset) > 0.5 and np.ptp(track.height) > 0.25
    # constant within a fixed step, as FixedUpdate moves it
    steps = np.floor((TIMES - T0) / FIXED_DT + 1e-9)
    same = np.diff(steps) == 0
    assert np.all(np.diff(track.offset)[same] == 0.0) and same.any()


def test_seeded_deterministic_and_seeds_differ() -> None:
    a = fly_track(TIMES, T0, (0.0, 0.0), SPEC, seed=1)
    b = fly_track(TIMES, T0, (0.0, 0.0), SPEC, seed=1)
    c = fly_track(TIMES, T0, (0.0, 0.0), SPEC, seed=2)
    np.testing.assert_array_equal(a.xy, b.xy)
    np.testing.assert_array_equal(a.height, b.height)
    assert np.abs(a.offset - c.offset).max() > 0.1


def test_simulator_path_and_ingest_track_agree() -> None:
    """The simulator builds a path over the trial's time limit and asks it per decision; ingest asks the
    logged rows only: where both are defined they are the same fly."""
    seed = fly_seed("scenario4", 1, 17, 1, T0)
    path = fly_path(T0, 120.0, (-4.0, 3.0), SPEC, seed)
    logged = TIMES[TIMES < T0 + 9.3]
    ingest = fly_track(logged, T0, (-4.0, 3.0), SPEC, seed)
    np.testing.assert_array_equal(path.at(logged).xy, ingest.xy)
    np.testing.assert_array_equal(path.at(logged).height, ingest.height)
    scalar = np.array([path.position(float(t)) for t in logged[::50]])
    np.testing.assert_allclose(scalar, ingest.xy[::50], atol=1e-12)


def test_seed_identifies_the_trial_not_the_person() -> None:
    base = fly_seed("scenario1", 1, 3, 0, 1777.058)
    assert base == fly_seed("scenario1", 1, 3, 0, 1777.058)
    others = {
        fly_seed("scenario1", 1, 4, 0, 1777.058),
        fly_seed("scenario1", 2, 3, 0, 1777.058),
        fly_seed("scenario1", 1, 3, 1, 1777.058),
        fly_seed("scenario1", 1, 3, 0, 1777.059),
        fly_seed("scenario2", 1, 3, 0, 1777.058),
    }
    assert base not in others and len(others) == 5


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ConfigError, match="fly_offset"):
        FlySpec(radius=0.75, speed=1.0, offset=-0.1)
    with pytest.raises(ConfigError, match="fly_min_height"):
        FlySpec(radius=0.75, speed=1.0, min_height=2.0, max_height=1.0)
    with pytest.raises(ConfigError, match="finite"):
        FlySpec(radius=float("nan"), speed=1.0)


def test_absurd_jitter_is_refused_and_a_huge_step_stays_cheap_and_bounded() -> None:
    with pytest.raises(ConfigError, match="within 1000 m"):
        FlySpec(radius=0.75, speed=1.0, offset=1e308, step=0.005)
    jumpy = FlySpec(radius=0.75, speed=1.0, offset=0.5, step=0.6, min_height=0.75, max_height=1.25)
    path = fly_path(T0, 120.0, (0.0, 0.0), jumpy, seed=3)  # a step crosses the range: new value each step
    assert path.offset.shape == (6001,) and np.all(np.abs(path.offset) <= 0.5) and np.ptp(path.offset) > 0.5
