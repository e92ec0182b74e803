"""The exit mass from the value iteration's own exponentials is the one from ``Q``, to the bit."""

from __future__ import annotations

import numpy as np

from stages.common.nav.mdp import N_ACTIONS, Grid
from stages.common.nav.policy import soft_value_iteration
from stages.validate_go1.occupancy import blocked_next_states
from stages.validate_go1.planning import exit_distribution


def test_the_exit_mass_from_the_value_iterations_terms_is_the_one_from_q(rng: np.random.Generator) -> None:
    grid = Grid((10.0, 8.0))
    n, h = grid.n_states, 30
    blocked = rng.random(n) < 0.15
    nxt = blocked_next_states(grid, blocked)
    cost = -rng.uniform(0.2, 2.0, 8)
    rewards = [(rng.normal(0, 2, n), rng.normal(-3, 2, n)), (rng.normal(0, 2, (h, n)), rng.normal(-3, 2, n))]
    r, e = rng.normal(0, 2, n), rng.normal(-3, 2, n)
    r[np.flatnonzero(~blocked)[:3]] = -np.inf  # the general recursion: states with no finite option
    rewards.append((r, e))
    e2 = e.copy()
    e2[np.flatnonzero(~blocked)[4]] = np.nan  # sums that are NaN: the policy from Q (NaN replaced)
    rewards.append((rng.normal(0, 2, n), e2))
    for k, (r, e) in enumerate(rewards):
        terms = (np.full((h, N_ACTIONS, n), np.nan), np.full((h, n), np.nan))
        with np.errstate(invalid="ignore"):
            q, _ = soft_value_iteration(r, e, cost, nxt, h, terms=terms)
        assert np.isfinite(terms[1]).all() == (k < 3)
        for start in rng.choice(np.flatnonzero(~blocked), 3, replace=False):
            want = exit_distribution(q, nxt, int(start))
            got = exit_distribution(q, nxt, int(start), terms=terms)
            assert got.tobytes() == want.tobytes()
            if k < 3:
                assert 0.5 < want.sum() <= 1.0 + 1e-12 and (want > 0).sum() > 5
