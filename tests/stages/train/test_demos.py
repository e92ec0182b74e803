"""Tracks become cell moves with stays counted apart; the stimulus is kept as the track an observer saw."""

from __future__ import annotations

import numpy as np
import pytest

from stages.common.nav.mdp import MOVES, Grid
from stages.train.demos import demo_from_track, resample
from stages.train.errors import DemoError, NoCueError

GRID = Grid((10.0, 10.0), 0.5)


def test_resample_is_linear_at_the_step() -> None:
    t = np.array([0.0, 0.25, 1.0])
    xy = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 1.5]])
    out = resample(t, xy, 0.1)
    assert out.shape == (11, 2)
    np.testing.assert_allclose(out[1], [0.2, 0.0])
    np.testing.assert_allclose(out[-1], [0.5, 1.5])


def test_moves_stays_and_jumps() -> None:
    # 0.1 s samples: two samples per cell moving east, then a teleport two cells north-east
    t = np.arange(7) * 0.1
    xy = np.array([[0.1, 0.1], [0.2, 0.1], [0.6, 0.1], [0.7, 0.1], [1.1, 0.1], [2.1, 0.6], [2.1, 0.6]])
    stim = np.array([[3.0, 3.0], [3.2, 3.0], [np.nan, np.nan]] + [[3.1, 3.0]] * 4)
    d = demo_from_track("e", "p", t, xy, stim, grid=GRID, dt=0.1)
    east, ne = MOVES.index((1, 0)), MOVES.index((1, 1))
    assert d.moves.tolist() == [east, east, ne, east]  # the 2-cell jump is filled diagonal first
    assert d.n_stays == 3 and d.n_steps == 7  # a filled jump counts its unit moves as steps
    assert len(d.states) == 5
    assert len(d.stimulus) == 6 and d.t0 == 0.0  # the NaN sample was not seen
    np.testing.assert_allclose(d.stimulus.t, [0.0, 0.1, 0.3, 0.4, 0.5, 0.6])
    assert np.all(GRID.chebyshev(d.states[:-1], d.states[1:]) == 1)


def test_positions_outside_the_room_are_clipped_in() -> None:
    t = np.arange(3) * 0.1
    xy = np.array([[4.9, 0.0], [5.6, 0.0], [7.0, 0.0]])
    d = demo_from_track("e", "p", t, xy, np.zeros((3, 2)), grid=GRID, dt=0.1)
    assert d.n_moves == 0 and d.n_stays == 2
    assert GRID.cell_xy(np.array([7.0, 0.0])).tolist() == [19, 10]


def test_broken_tracks_refused() -> None:
    with pytest.raises(DemoError, match="time goes backwards"):
        demo_from_track("e", "p", np.array([0.0, -1.0]), np.zeros((2, 2)), np.zeros((2, 2)), grid=GRID)
    with pytest.raises(NoCueError, match="no finite stimulus"):
        demo_from_track("e", "p", np.array([0.0, 1.0]), np.zeros((2, 2)), np.full((2, 2), np.nan), grid=GRID)
