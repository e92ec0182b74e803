"""The numpy soft value iteration equals the module doc's recursion written out on ``(S, 9)`` rows."""

from __future__ import annotations

import numpy as np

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
