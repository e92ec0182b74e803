"""Soft value iteration and visitations against brute-force enumeration on a tiny MDP; gradient identity."""

from __future__ import annotations

import itertools

import numpy as np
import torch

from stages.common.nav.mdp import MOVE_TYPE, N_MOVES, Grid
from stages.common.nav.policy import soft_value_iteration
from stages.train.softvi import Visitations, demo_nll, forward_visitations, soft_values, surrogate_loss

HORIZON = 4
GRID = Grid((1.0, 1.5), 0.5)  # 2 x 3 cells


def _trajectories(nxt: np.ndarray, start: int, horizon: int) -> list[tuple[list[int], list[int]]]:
    """Every (states, moves) path from ``start`` with at most ``horizon - 1`` moves (then an exit)."""
    out = []
    for n_moves in range(horizon):
        for moves in itertools.product(range(N_MOVES), repeat=n_moves):
            states = [start]
            for a in moves:
                if nxt[states[-1], a] < 0:
                    break
                states.append(int(nxt[states[-1], a]))
            else:
                out.append((states, list(moves)))
    return out


def _brute(r: np.ndarray, e: np.ndarray, c: np.ndarray, start: int):
    """log Z and expected visits, exits and per-type moves of P(path) proportional to exp(return)."""
    trajs = _trajectories(GRID.next_states(), start, HORIZON)
    ret = np.array([r[s].sum() + c[m].sum() + e[s[-1]] for s, m in trajs])
    log_z = np.logaddexp.reduce(ret)
    p = np.exp(ret - log_z)
    visits, exits, types = np.zeros(GRID.n_states), np.zeros(GRID.n_states), np.zeros(2)
    for w, (s, m) in zip(p, trajs, strict=True):
        np.add.at(visits, s, w)
        exits[s[-1]] += w
        np.add.at(types, MOVE_TYPE[m], w)
    return log_z, visits, exits, types


def _maps(rng: np.random.Generator):
    r, e, tc = rng.normal(size=GRID.n_states), rng.normal(size=GRID.n_states), rng.normal(size=2)
    shape = (1, GRID.ny, GRID.nx)
    return r, e, tc, torch.tensor(r.reshape(shape)), torch.tensor(e.reshape(shape)), torch.tensor(tc)


def test_soft_values_and_visitations_match_enumeration(rng: np.random.Generator) -> None:
    r, e, tc, rt, et, tct = _maps(rng)
    sv = soft_values(rt, et, tct, HORIZON)
    _, v_np = soft_value_iteration(r, e, tc[MOVE_TYPE], GRID.next_states(), HORIZON)
    for start in range(GRID.n_states):
        log_z, visits, exits, types = _brute(r, e, tc[MOVE_TYPE], start)
        assert np.isclose(sv.v[0, 0].flatten()[start].item(), log_z)
        assert np.isclose(v_np[0, start], log_z)
        vis = forward_visitations(sv, et, torch.tensor([start]))
        np.testing.assert_allclose(vis.states[0].flatten().numpy(), visits, atol=1e-10)
        np.testing.assert_allclose(vis.exits[0].flatten().numpy(), exits, atol=1e-10)
        np.testing.assert_allclose(vis.moves[0].numpy(), types, atol=1e-10)
        assert np.isclose(exits.sum(), 1.0)


def test_loss_gradient_is_visitation_difference(rng: np.random.Generator) -> None:
    r, e, tc, rt, et, tct = _maps(rng)
    for x in (rt, et, tct):
        x.requires_grad_(True)
    nxt = GRID.next_states()
    path = [0, int(nxt[0, 0])]
    path.append(int(nxt[path[1], 2]))  # 0 -E-> s1 -N-> s2, exit
    demo = Visitations(torch.zeros_like(rt), torch.zeros_like(et), torch.zeros(1, 2, dtype=torch.float64))
    for s in path:
        demo.states.view(-1)[s] += 1
    demo.exits.view(-1)[path[-1]] = 1
    demo.moves[0, 0] = 2  # both moves straight
    start = torch.tensor([0])
    sv = soft_values(rt, et, tct, HORIZON)
    nll = demo_nll(rt, et, tct, sv, start=start, demo=demo).sum()
    log_z, *_ = _brute(r, e, tc[MOVE_TYPE], 0)
    assert np.isclose(nll.item(), log_z - (r[path].sum() + 2 * tc[0] + e[path[-1]]))
    g_r, g_e, g_c = torch.autograd.grad(nll, (rt, et, tct))
    exp = forward_visitations(
        soft_values(rt.detach(), et.detach(), tct.detach(), HORIZON), et.detach(), start
    )
    np.testing.assert_allclose(g_r.numpy(), (exp.states - demo.states).numpy(), atol=1e-10)
    np.testing.assert_allclose(g_e.numpy(), (exp.exits - demo.exits).numpy(), atol=1e-10)
    np.testing.assert_allclose(g_c.numpy(), (exp.moves - demo.moves).sum(0).numpy(), atol=1e-10)
    sur = surrogate_loss(rt, et, tct, exp, demo)
    s_r, s_e, s_c = torch.autograd.grad(sur, (rt, et, tct))
    assert torch.allclose(s_r, g_r) and torch.allclose(s_e, g_e) and torch.allclose(s_c, g_c)


def _brute_steps(r: np.ndarray, e: np.ndarray, c: np.ndarray, start: int):
    """As :func:`_brute` for per-step maps ``r, e (H, S)``: visits and exits per step."""
    trajs = _trajectories(GRID.next_states(), start, HORIZON)
    ret = np.array(
        [sum(r[t, st] for t, st in enumerate(s)) + c[m].sum() + e[len(s) - 1, s[-1]] for s, m in trajs]
    )
    log_z = np.logaddexp.reduce(ret)
    p = np.exp(ret - log_z)
    visits, exits, types = np.zeros((HORIZON, GRID.n_states)), np.zeros((HORIZON, GRID.n_states)), np.zeros(2)
    for w, (s, m) in zip(p, trajs, strict=True):
        for t, st in enumerate(s):
            visits[t, st] += w
        exits[len(s) - 1, s[-1]] += w
        np.add.at(types, MOVE_TYPE[m], w)
    return log_z, visits, exits, types


def test_time_varying_rewards_in_a_batch_match_enumeration(rng: np.random.Generator) -> None:
    """Batch of 3 episodes, each with its own reward per step and large offsets (+-40 nats between steps)."""
    batch, shape = 3, (GRID.ny, GRID.nx)
    r = rng.normal(size=(HORIZON, batch, GRID.n_states)) * 3 + rng.normal(size=(HORIZON, batch, 1)) * 40
    e = rng.normal(size=(HORIZON, batch, GRID.n_states)) * 3 + rng.normal(size=(1, batch, 1)) * 40
    tc = rng.normal(size=2)
    rt, et = torch.tensor(r.reshape(HORIZON, batch, *shape)), torch.tensor(e.reshape(HORIZON, batch, *shape))
    starts = torch.tensor([0, 3, 5])
    sv = soft_values(rt, et, torch.tensor(tc), HORIZON)
    vis = forward_visitations(sv, et, starts)
    assert vis.states.shape == (HORIZON, batch, *shape)
    for b, start in enumerate(starts.tolist()):
        log_z, visits, exits, types = _brute_steps(r[:, b], e[:, b], tc[MOVE_TYPE], start)
        assert np.isclose(sv.v[0, b].flatten()[start].item(), log_z)
        np.testing.assert_allclose(vis.states[:, b].reshape(HORIZON, -1).numpy(), visits, atol=1e-9)
        np.testing.assert_allclose(vis.exits[:, b].reshape(HORIZON, -1).numpy(), exits, atol=1e-9)
        np.testing.assert_allclose(vis.moves[b].numpy(), types, atol=1e-9)
        _, v_np = soft_value_iteration(r[:, b], e[:, b], tc[MOVE_TYPE], GRID.next_states(), HORIZON)
        assert np.isclose(v_np[0, start], log_z)


def test_time_varying_gradient_is_the_per_step_visitation_difference(rng: np.random.Generator) -> None:
    batch, shape = 2, (GRID.ny, GRID.nx)
    rt = torch.tensor(rng.normal(size=(HORIZON, batch, *shape)), requires_grad=True)
    et = torch.tensor(rng.normal(size=(HORIZON, batch, *shape)), requires_grad=True)
    tct = torch.tensor(rng.normal(size=2), requires_grad=True)
    nxt = GRID.next_states()
    path = [0, int(nxt[0, 0])]  # 0 -E-> s1, exit at step 1
    demo = Visitations(torch.zeros_like(rt), torch.zeros_like(et), torch.zeros(batch, 2, dtype=torch.float64))
    for b in range(batch):
        for t, s in enumerate(path):
            demo.states[t, b].view(-1)[s] = 1
        demo.exits[1, b].view(-1)[path[-1]] = 1
        demo.moves[b, 0] = 1
    start = torch.tensor([0, 0])
    nll = demo_nll(rt, et, tct, soft_values(rt, et, tct, HORIZON), start=start, demo=demo).sum()
    grads = torch.autograd.grad(nll, (rt, et, tct))
    with torch.no_grad():
        sv = soft_values(rt, et, tct, HORIZON)
        expected = forward_visitations(sv, et, start)
    r2, e2, c2 = (x.detach().clone().requires_grad_(True) for x in (rt, et, tct))
    sur = torch.autograd.grad(surrogate_loss(r2, e2, c2, expected, demo), (r2, e2, c2))
    for g, h in zip(grads, sur, strict=True):
        np.testing.assert_allclose(g.numpy(), h.numpy(), atol=1e-9)
