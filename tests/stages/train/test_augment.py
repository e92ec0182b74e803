"""Room-symmetry copies (``stages.train.augment``): a copy is the demo that the moved track would give."""

from __future__ import annotations

import numpy as np
import pytest

from stages.common.nav.mdp import Grid
from stages.train.augment import room_symmetries, symmetric_copies, transformed
from stages.train.demos import demo_from_track
from stages.train.fit import epoch_order


def _track(rng: np.random.Generator, grid: Grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    w, h = grid.room_size_xy
    t = np.arange(0.0, 12.0, 0.02)
    steps = rng.normal(0.0, 0.03, (t.size, 2)) + np.array([0.012, -0.007])
    xy = np.clip(
        rng.uniform([-w / 3, -h / 3], [w / 3, h / 3]) + np.cumsum(steps, axis=0), -w / 2 + 0.1, w / 2 - 0.1
    )
    fly = rng.uniform(-1.0, 1.0, 2) + 0.8 * np.stack([np.cos(t), np.sin(t)], axis=-1)
    return t, xy, fly


@pytest.mark.parametrize(("room", "count"), [((8.0, 8.0), 8), ((10.0, 6.0), 4)])
def test_a_copy_is_the_demo_of_the_moved_track(room: tuple[float, float], count: int) -> None:
    grid = Grid(room, room[0] / 20)
    rng = np.random.default_rng(3)
    t, xy, fly = _track(rng, grid)
    demo = demo_from_track("e", "p-x", t, xy, fly, grid=grid, goal_xy=np.array([0.4, -1.1]))
    mats = room_symmetries(room)
    assert len(mats) == count and np.array_equal(mats[0], np.eye(2))
    for a in mats:
        copy = transformed(demo, a, grid)
        direct = demo_from_track("e", "p-x", t, xy @ a.T, fly @ a.T, grid=grid)
        assert np.array_equal(copy.states, direct.states)
        assert np.array_equal(copy.moves, direct.moves)
        np.testing.assert_allclose(copy.seen.xy, direct.seen.xy)
        np.testing.assert_allclose(copy.goal_xy, a @ np.array([0.4, -1.1]))
    reflected = transformed(demo, mats[1], grid)
    assert not np.array_equal(reflected.states, demo.states)  # a copy really moves the episode


def test_copies_are_episode_major_and_each_epoch_draws_one_per_episode() -> None:
    grid = Grid((8.0, 8.0), 0.4)
    rng = np.random.default_rng(0)
    demos = [demo_from_track(f"e{i}", "p-x", *_track(rng, grid), grid=grid) for i in range(5)]
    copies, v = symmetric_copies(demos, grid)
    assert v == 8 and len(copies) == 40
    assert [c.episode_id for c in copies[::8]] == [d.episode_id for d in demos]
    assert all(copies[8 * i] is demos[i] for i in range(5))
    order = epoch_order(5, v, seed=0, stage=1, epoch=0)
    assert sorted(order // v) == list(range(5))  # every episode once, in one of its copies
    draws = {int(x) % v for e in range(20) for x in epoch_order(5, v, seed=0, stage=1, epoch=e)}
    assert len(draws) == v  # over epochs every symmetry is drawn
    assert np.array_equal(order, epoch_order(5, v, seed=0, stage=1, epoch=0))  # seeded
    assert np.array_equal(epoch_order(5, 1, seed=0, stage=1, epoch=0) * v, order - order % v)
