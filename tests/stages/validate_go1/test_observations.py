"""The robot's observation stream: the incremental cue equals the batch cue training computes, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from schemas.errors import ConfigError
from stages.common.nav.belief import CueSpec, cue_at, observe
from stages.validate_go1.observations import Observations


def test_incremental_cue_equals_the_batch_cue_at_every_tick() -> None:
    rng = np.random.default_rng(3)
    obs = Observations(CueSpec(min_points=5))
    t, xy = [], []
    for k in range(300):
        now = 0.1 * k
        if rng.random() < 0.6:  # seen in some ticks only: a noisy arc of a 1.2 m circle round (2, -1)
            a = 0.8 * now
            p = (
                2.0 + 1.2 * math.cos(a) + rng.normal(0, 0.05),
                -1.0 + 1.2 * math.sin(a) + rng.normal(0, 0.05),
            )
            obs.add(now, *p)
            t.append(now)
            xy.append(p)
        got = obs.cue(now)
        want = cue_at(observe(np.asarray(t), np.asarray(xy).reshape(-1, 2)), now, CueSpec(min_points=5))
        np.testing.assert_array_equal(got.points, want.points)
        np.testing.assert_array_equal(got.scalars, want.scalars)
    assert obs.cue(30.0).scalar("fitted")[0] == 1.0
    np.testing.assert_allclose(obs.cue(30.0).point("centre")[0], (2.0, -1.0), atol=0.05)
    s = obs.sightings()
    assert len(s) == len(t) == len(obs) and bool(s.in_view.all())
    np.testing.assert_array_equal(s.xy, np.asarray(xy))


def test_before_any_sighting_the_cue_is_empty_and_time_must_not_run_back() -> None:
    obs = Observations()
    cue = obs.cue(1.0)
    assert not obs.seen and np.isnan(cue.points).all() and not cue.scalars.any()
    obs.add(2.0, 1.0, 1.0)
    with pytest.raises(ConfigError, match="before the last one"):
        obs.add(1.5, 0.0, 0.0)
