"""The sightings reward's static maps (phi over the offset table, the wall term) are computed once per grid
and weights, and the forward that reads them from the store equals the one that recomputes them."""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from stages.common.nav.mdp import Grid
from stages.common.nav.observation import SightingStream
from stages.common.nav.reward import SightingSpec, plan_inputs, reward_maps, static_maps

SPEC = SightingSpec(max_per_fly=8, phi_out=4, phi_hidden=(8,), tau_hidden=(4,), rho_hidden=(8, 8))


def _nets(seed: int) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    rng = np.random.default_rng(seed)
    p = SPEC.phi_out
    sizes = {"phi": [3, 8, p], "tau": [2, 4, 1], "rho": [2 * p + 2, 8, 8, 2], "wall": [1, 4, 1]}
    return {
        n: [(rng.normal(size=(a, b)), rng.normal(size=b)) for a, b in pairwise(s)] for n, s in sizes.items()
    }


def _plans(grid: Grid) -> list:
    stream = SightingStream(2)
    for k in range(40):
        t = 0.1 * k
        stream.add(t, np.array([1.5 * np.cos(t), np.sin(t)]), fly=k % 2, in_view=k % 5 != 0)
    seen = stream.sightings().seen()
    return [plan_inputs(seen, now, grid, SPEC, 2) for now in (1.0, 2.5, 4.0)]


def test_the_cached_forward_equals_the_recomputed_one_and_follows_the_weights() -> None:
    grid = Grid((7.0, 5.0), 0.5)
    nets, plans = _nets(0), _plans(grid)
    fresh = reward_maps(nets, grid, SPEC, plans, cache=False)
    first = reward_maps(nets, grid, SPEC, plans)
    again = reward_maps(nets, grid, SPEC, plans)  # from the store
    for got in (first, again):
        assert all(np.array_equal(a, b) for a, b in zip(got, fresh, strict=True))
    table, _, wall = static_maps(nets, grid, SPEC)
    assert table is static_maps(nets, grid, SPEC)[0] and not table.flags.writeable
    nets["wall"][0][0][...] += 1.0  # weights changed in place (as a trainer does): never served stale
    changed = reward_maps(nets, grid, SPEC, plans)
    assert not np.array_equal(changed[0], fresh[0])
    assert np.array_equal(changed[0], reward_maps(nets, grid, SPEC, plans, cache=False)[0])
    other = Grid((9.0, 6.0), 0.5)  # another room: its own maps
    assert static_maps(nets, other, SPEC)[2].shape == (other.n_states,) != wall.shape
