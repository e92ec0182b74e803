"""Cue features: causal, blind to the goal, and the training lattice gives the robot's numbers exactly."""

from __future__ import annotations

import numpy as np

from stages.common.nav.belief import observe
from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import (
    FeatureSpec,
    cue_inputs,
    cue_state,
    episode_cue,
    lattice_index,
    lattice_inputs,
)
from stages.train.data import encode
from stages.train.demos import demo_from_track

GRID = Grid((10.0, 10.0), 0.5)
SPEC = FeatureSpec(kind="circle", seconds_per_step=0.4)


def _fly(t: np.ndarray, centre: tuple[float, float], radius: float = 1.2) -> np.ndarray:
    return np.asarray(centre) + radius * np.stack([np.cos(0.8 * t), np.sin(0.8 * t)], axis=-1)


def _track(n: int = 300) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) * 0.05
    xy = np.stack([np.linspace(-4, 1, n), np.linspace(-4, 2, n)], axis=-1)
    return t, xy


def test_no_cue_feature_changes_when_the_goal_moves() -> None:
    t, xy = _track()
    fly = _fly(t, (1.5, 2.0))
    a = demo_from_track(
        "e", "p", t, xy, fly, grid=GRID, goal_xy=np.array([1.5, 2.0]), goal_source="true_goal"
    )
    b = demo_from_track(
        "e", "p", t, xy, fly, grid=GRID, goal_xy=np.array([-3.0, 4.0]), goal_source="true_goal"
    )
    da, db = encode([a], GRID, SPEC, 48), encode([b], GRID, SPEC, 48)
    assert np.array_equal(da.cue_base.numpy(), db.cue_base.numpy())
    assert np.array_equal(da.lattice.numpy(), db.lattice.numpy())


def test_a_step_sees_nothing_after_its_wall_time() -> None:
    t, xy = _track()
    fly = _fly(t, (1.5, 2.0))
    later = fly.copy()
    cut = 20 * 0.4  # wall time of model step 20
    later[t > cut] += 3.0  # the fly goes elsewhere after step 20's time
    a = demo_from_track("e", "p", t, xy, fly, grid=GRID)
    b = demo_from_track("e", "p", t, xy, later, grid=GRID)
    ba, bb = (encode([d], GRID, SPEC, 48).cue_base.numpy()[0] for d in (a, b))
    assert np.array_equal(ba[:21], bb[:21])
    assert not np.array_equal(ba[21:], bb[21:])


def test_the_lattice_gives_the_numbers_the_robot_computes() -> None:
    t = np.arange(200) * 0.1
    track = observe(t, _fly(t, (0.7, -1.3)))
    for grid in (GRID, Grid((7.3, 5.1), 0.5)):
        cue = episode_cue(track, SPEC.step_times(0.0, 30), SPEC)
        state = cue_state(grid, cue, SPEC)
        direct = cue_inputs(grid, state, SPEC)
        table = lattice_inputs(grid, SPEC)[lattice_index(grid, state, SPEC)]
        np.testing.assert_array_equal(direct, table)
        assert state.bin[0] == 0 and state.bin[-1] == SPEC.n_bins - 1  # the spread grows as the arc is seen


def test_centre_mode_holds_the_whole_tracks_centre_from_the_first_step() -> None:
    t = np.arange(200) * 0.1
    track = observe(t, _fly(t, (0.7, -1.3)))
    oracle = episode_cue(track, SPEC.step_times(0.0, 10), FeatureSpec(kind="circle", stimulus="centre"))
    np.testing.assert_allclose(oracle.point("centre"), np.repeat([[0.7, -1.3]], 10, axis=0), atol=1e-6)
    causal = episode_cue(track, SPEC.step_times(0.0, 10), SPEC)
    assert np.linalg.norm(causal.point("centre")[0] - [0.7, -1.3]) > 0.5  # one sample: not the centre
