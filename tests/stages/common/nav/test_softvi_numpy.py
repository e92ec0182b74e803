"""The numpy soft value iteration equals the module doc's recursion written out on ``(S, 9)`` rows."""

from __future__ import annotations

import numpy as np
import pytest

from schemas.errors import ConfigError
from stages.common.nav import policy as policy_module
from stages.common.nav.mdp import EXIT, N_ACTIONS, N_MOVES, Grid
from stages.common.nav.policy import soft_value_iteration


def _written_out(r: np.ndarray, e: np.ndarray, c: np.ndarray, nxt: np.ndarray, h: int) -> tuple:
    r_all, e_all = np.broadcast_to(r, (h, nxt.shape[0])), np.broadcast_to(e, (h, nxt.shape[0]))
    q = np.empty((h, nxt.shape[0], N_ACTIONS))
    v = np.full((h + 1, nxt.shape[0]), -np.inf)
    for t in range(h - 1, -1, -1):
        nv = np.where(nxt < 0, -np.inf, v[t + 1][np.maximum(nxt, 0)])
        q[t, :, :N_MOVES] = r_all[t][:, None] + c[None, :] + nv
        q[t, :, EXIT] = r_all[t] + e_all[t]
        top = q[t].max(axis=1)
        safe = np.where(np.isfinite(top), top, 0.0)
        with np.errstate(divide="ignore"):
            v[t] = safe + np.log(np.exp(q[t] - safe[:, None]).sum(axis=1))
    return q, v


def test_value_iteration_equals_the_recursion_with_walls_and_rewards_per_step() -> None:
    grid = Grid((6.0, 4.0), 0.5)
    rng = np.random.default_rng(3)
    nxt = grid.next_states().copy()
    nxt[rng.random(nxt.shape) < 0.2] = -1  # walls block a fifth of the moves
    nxt[7] = -1  # a state with only the exit
    c = -rng.uniform(0.1, 1.0, N_MOVES)
    for r, e in (
        (rng.normal(size=grid.n_states), rng.normal(size=grid.n_states)),
        (3 * rng.normal(size=(12, grid.n_states)), rng.normal(size=(12, grid.n_states))),
    ):
        q, v = soft_value_iteration(r, e, c, nxt, 12)
        q0, v0 = _written_out(r, e, c, nxt, 12)
        assert q.shape == q0.shape and q.flags.c_contiguous
        assert np.array_equal(np.isinf(q), np.isinf(q0)) and np.array_equal(np.isinf(v), np.isinf(v0))
        np.testing.assert_allclose(q[np.isfinite(q0)], q0[np.isfinite(q0)], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(v[np.isfinite(v0)], v0[np.isfinite(v0)], rtol=1e-12, atol=1e-12)
        assert np.array_equal(q.argmax(axis=2), q0.argmax(axis=2))


def test_the_bounded_path_and_given_arrays_give_the_general_recursion_to_the_bit() -> None:
    # finite rewards take the sentinel path (no shift replacement); written into used arrays (NaN-filled),
    # the tables are the general path's bit for bit; non-finite rewards take the general path
    grid = Grid((6.0, 4.0), 0.5)
    rng = np.random.default_rng(7)
    nxt = grid.next_states().copy()
    nxt[rng.random(nxt.shape) < 0.2] = -1
    nxt[7] = -1
    c = -rng.uniform(0.1, 1.0, N_MOVES)
    n, h = grid.n_states, 12
    cases = [(rng.normal(size=n), rng.normal(size=n)), (rng.normal(size=(h, n)), 5 * rng.normal(size=n))]
    cases.append((np.where(np.arange(n) == 3, -0.0, rng.normal(size=n)), np.zeros(n)))  # a -0.0 reward
    for r, e in cases:
        used = (np.full((h, n, N_ACTIONS), np.nan), np.full((h + 1, n), np.nan))
        terms = (np.full((h, N_ACTIONS, n), np.nan), np.full((h, n), np.nan))
        got = soft_value_iteration(r, e, c, nxt, h, out=used, terms=terms)
        assert got[0] is used[0] and got[1] is used[1]
        fresh = (np.empty((h, n, N_ACTIONS)), np.empty((h + 1, n)))
        fresh_terms = (np.empty((h, N_ACTIONS, n)), np.empty((h, n)))
        want = policy_module._soft_value_iteration_any(
            r, e, c, nxt, h, q_out=fresh[0], v=fresh[1], terms=fresh_terms
        )
        assert np.array_equal(soft_value_iteration(r, e, c, nxt, h)[0], got[0])  # without terms: the same
        for a, b in zip((*got, *terms), (*want, *fresh_terms), strict=True):
            assert a.tobytes() == b.tobytes()
    r, e = rng.normal(size=n), rng.normal(size=n)
    r[[2, 5]] = -np.inf, 1e306  # a cell never worth entering, and one too large for the bounded path
    q, v = soft_value_iteration(r, e, c, nxt, h)
    q0, v0 = _written_out(r, e, c, nxt, h)
    assert np.array_equal(np.isinf(v), np.isinf(v0)) and np.isneginf(v[:h, 2]).all()
    assert np.array_equal(q.argmax(axis=2), q0.argmax(axis=2))
    with pytest.raises(ConfigError, match="out has shapes"):
        soft_value_iteration(r, e, c, nxt, h, out=(np.empty((h, n, 9)), np.empty((h, n))))
