"""The causal likelihood: each decision from a plan that holds the cue of its own step (the training loss).

At model step ``t`` the observer knows the cue up to the step's wall time and nothing later, so the
decision at ``t`` comes from the soft policy of the reward built from that cue, held for every later step:
``pi_t(a|s) = exp(Q^{c_t}_t(s, a) - V^{c_t}_t(s))`` where ``Q^c, V^c`` are the finite-horizon soft values
(``stages.train.softvi``) of the static maps ``r^c, e^c`` and ``c_t`` is the snapped cue at step ``t``.
This is what the robot does (``Policy.plan`` with what it has seen; ``Policy.causal_rollout``) and what
the evaluation scores. A single value iteration over the per-step maps (``soft_values`` with a step axis)
would instead let a decision at ``t`` see later cues through ``V_{t+1}``: the fly's future, which no
observer has.

Per batch the distinct snapped cues of its episodes (about ten per episode, fewer where episodes share a
cue) are planned in one batched value iteration without autograd. The NLL is
``sum_t V_t(s_t) - sum_{t<L} V_{t+1}(s_{t+1}) - [sum_t r(s_t) + sum c_a + e(s_L)]`` (each term in its
step's plan), and the gradient of ``V_t(s)`` is the soft
policy's expected visitations from ``(t, s)``: one signed forward pass per plan
(``stages.train.softvi.source_visitations``: +1 at every ``(t, s_t)``, -1 at every ``(t + 1, s_{t+1})``)
gives them all, and :func:`causal_surrogate` has the NLL's exact gradient (autograd through the value
iteration gives the same numbers, ten times slower; ``tests/stages/train/test_causal.py``).
"""

from __future__ import annotations

from typing import Any

import torch

from stages.common.nav.mdp import EXIT, MOVE_TYPE, N_MOVES
from stages.train.softvi import soft_values, source_visitations

__all__ = ["batch_keys", "causal_nll", "causal_surrogate"]

_TYPE = torch.as_tensor(MOVE_TYPE)


def batch_keys(data: Any, idx: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``keys (B, H)``: the row of each (episode, step) among the batch's distinct plans, and the plan key
    ``(K,)`` of each (``cue_base``: a snapped cue's lattice base, or a sightings plan's index); episodes
    share a plan where their keys agree."""
    uniq, keys = torch.unique(data.cue_base[idx], return_inverse=True)
    return keys, uniq


def causal_nll(model: Any, data: Any, idx: torch.Tensor) -> torch.Tensor:
    """``(B,)`` exact causal NLL of episodes ``idx`` (module doc); differentiable in the model (slowly:
    training uses :func:`causal_surrogate`)."""
    keys, base = batch_keys(data, idx)
    r, e = model.key_maps(data, base)
    tc = model.plan_costs(data, base)
    v = soft_values(r, e, tc, data.horizon).v.flatten(2)  # (H + 1, K, S)
    return _nll(tc, data, idx, keys, (r, e, v))


def _nll(
    tc: torch.Tensor,
    data: Any,
    idx: torch.Tensor,
    keys: torch.Tensor,
    rev: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
) -> torch.Tensor:
    r, e, v = rev
    h = data.horizon
    rf, ef = r.flatten(1), e.flatten(1)
    steps, acts = data.steps[idx], data.acts[idx]
    valid = steps >= 0
    s = steps.clamp(min=0)
    s_next = torch.cat([s[:, 1:], torch.zeros_like(s[:, :1])], dim=1).clamp(min=0)
    t = torch.arange(h)[None, :].expand_as(s)
    r_here = rf[keys, s]
    move = r_here + tc[keys, _TYPE[acts.clamp(0, N_MOVES - 1)]] + v[t + 1, keys, s_next]
    q = torch.where(acts == EXIT, r_here + ef[keys, s], move)
    return torch.where(valid, v[t, keys, s] - q, torch.zeros_like(q)).sum(dim=1)


def causal_surrogate(model: Any, data: Any, idx: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(B,)`` causal NLL (no autograd) and a scalar whose gradient in the model is the summed NLL's."""
    keys, base = batch_keys(data, idx)
    r, e = model.key_maps(data, base)
    tc = model.plan_costs(data, base)  # (K, 2) nats per move type in each plan's room
    k, (h, s) = base.shape[0], (data.horizon, data.grid.n_states)
    with torch.no_grad():
        sv = soft_values(r.detach(), e.detach(), tc.detach(), h)
        nll = _nll(tc.detach(), data, idx, keys, (r.detach(), e.detach(), sv.v.flatten(2)))
        steps, valid = data.steps[idx], data.steps[idx] >= 0
        b_i, t_i = valid.nonzero(as_tuple=True)
        here = (t_i, keys[b_i, t_i], steps[b_i, t_i])
        moved = t_i < data.last[idx][b_i]  # steps that move on: their Q holds V_{t+1}(s_{t+1})
        ahead = (t_i[moved] + 1, keys[b_i[moved], t_i[moved]], steps[b_i[moved], t_i[moved] + 1])
        sources = torch.zeros(h, k, s, dtype=torch.float64)
        sources.index_put_(here, torch.ones(len(t_i), dtype=torch.float64), accumulate=True)
        sources.index_put_(ahead, -torch.ones(int(moved.sum()), dtype=torch.float64), accumulate=True)
        expected = source_visitations(sv, sources.reshape(h, k, data.grid.ny, data.grid.nx))
        demo_r = torch.zeros(k, s, dtype=torch.float64)
        demo_r.index_put_(here[1:], torch.ones(len(t_i), dtype=torch.float64), accumulate=True)
        last = data.last[idx]
        rows = torch.arange(idx.shape[0])
        demo_e = torch.zeros(k, s, dtype=torch.float64)
        demo_e.index_put_(
            (keys[rows, last], steps[rows, last]), torch.ones(len(rows), dtype=torch.float64), accumulate=True
        )
        demo_m = torch.zeros(k, 2, dtype=torch.float64)  # demonstrated moves per plan and type
        mv = (b_i[moved], t_i[moved])
        demo_m.index_put_(
            (keys[mv], _TYPE[data.acts[idx][mv]]),
            torch.ones(len(mv[0]), dtype=torch.float64),
            accumulate=True,
        )
    shape = (k, data.grid.ny, data.grid.nx)
    surrogate = (
        ((expected.states - demo_r.reshape(shape)) * r).sum()
        + ((expected.exits - demo_e.reshape(shape)) * e).sum()
        + ((expected.moves - demo_m) * tc).sum()
    )
    return nll, surrogate
