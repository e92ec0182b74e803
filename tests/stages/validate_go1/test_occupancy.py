"""The room maps: where the body fits, paths around boxes, and the policy grid's blocked cells."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np

from stages.common.nav.mdp import Grid
from stages.validate_go1.occupancy import BODY_CLEARANCE, Occupancy, blocked_cells, blocked_next_states


def test_free_space_keeps_the_body_off_walls_and_boxes() -> None:
    occ = Occupancy((6.0, 6.0), ((1.0, 1.0, 0.5, 0.5),))
    assert occ.free(0.0, 0.0) and not occ.free(2.9, 0.0) and not occ.free(1.0, 1.0)
    assert not occ.free(1.0, 1.0 + 0.5 + BODY_CLEARANCE - 0.1) and occ.free(
        1.0, 1.0 + 0.5 + BODY_CLEARANCE + 0.1
    )
    # a goal 0.2 m from two walls: the nearest place the body fits is within a 0.3 m goal circle
    x, y = occ.nearest_free(2.8, -2.8)
    assert occ.free(x, y) and math.dist((x, y), (2.8, -2.8)) < 0.3


def test_paths_go_around_and_unreachable_is_empty() -> None:
    occ = Occupancy((10.0, 10.0), ((0.0, -1.0, 0.1, 4.0),))  # a partition with a gap at the north wall
    path = occ.path((-3.0, -3.0), (3.0, -3.0))
    assert path[0] == (-3.0, -3.0) and path[-1] == (3.0, -3.0)
    assert all(occ.segment_free(a, b) for a, b in pairwise(path))
    assert max(y for _, y in path) > 3.0 and 13.0 < occ.path_length((-3.0, -3.0), (3.0, -3.0)) < 16.0
    assert occ.path((-3.0, 0.0), (-1.0, 0.0)) == [(-3.0, 0.0), (-1.0, 0.0)]  # free: the straight segment
    sealed = Occupancy((10.0, 10.0), ((0.0, 0.0, 0.1, 5.0),))
    assert sealed.path((-3.0, 0.0), (3.0, 0.0)) == [] and math.isinf(
        sealed.path_length((-3.0, 0.0), (3.0, 0.0))
    )


def test_planning_grid_blocks_cells_under_boxes_and_moves_into_them() -> None:
    grid = Grid((10.0, 10.0), 0.5)
    thin = ((0.0, 0.0, 0.05, 2.0),)  # 10 cm thick: no cell centre lies inside it, yet it must block
    blocked = blocked_cells(grid, thin)
    assert blocked.sum() >= 2 * 8 and not blocked[grid.state_of(np.array([2.0, 0.0]))]
    nxt = blocked_next_states(grid, blocked)
    into = nxt[nxt >= 0]
    assert not blocked[into].any()  # no move enters a blocked cell
    s = int(grid.state_of(np.array([-0.75, 2.25])))  # beside the top end: no diagonal past the corner
    assert nxt[s, 1] == -1 or not blocked[grid.state_of(np.array([-0.25, 2.25]))]
    assert (blocked_next_states(grid, np.zeros(grid.n_states, bool)) == grid.next_states()).all()


def test_known_cells_are_those_the_rays_crossed_whenever_they_are_read() -> None:
    from stages.validate_go1.mapping import RangeScan  # noqa: PLC0415

    angles = np.linspace(0.0, 2 * math.pi, 90, endpoint=False)
    east = RangeScan((-3.0, 0.0), angles, np.where(np.cos(angles) > 0.99, 2.0, np.inf), 8.0)
    west = RangeScan((3.0, 0.0), angles, np.full(90, np.inf), 8.0)
    read_between, read_at_end = Occupancy((10.0, 10.0)), Occupancy((10.0, 10.0))
    read_between.add_scan(east)
    assert read_between.known[50, 22] and not read_between.known[50, 60]  # a ray east stops at x = -1
    assert read_between.occupied_at(np.array([-1.0]), np.array([0.0]))[0] and read_between.version == 1
    for occ in (read_between, read_at_end):
        if occ is read_at_end:
            occ.add_scan(east)
        occ.add_scan(west)
    assert np.array_equal(read_between.known, read_at_end.known) and read_at_end.known[50, 60]
