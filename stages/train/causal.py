"""The causal likelihood: each decision from a plan that holds the cue of its own step (the training loss).

At model step ``t`` the observer knows the cue up to the step's wall time and nothing later, so the
decision at ``t`` comes from the soft policy of the reward built from that cue, held for every later step:
``pi_t(a|s) = exp(Q^{c_t}_t(s, a) - V^{c_t}_t(s))`` where ``Q^c, V^c`` are the finite-horizon soft values
(``stages.train.softvi``) of the static maps ``r^c, e^c`` and ``c_t`` is the snapped cue at step ``t``.
This is what the robot does (``Policy.plan`` with what it has seen; ``Policy.causal_rollout``) and what
the evaluation scores. A single value iteration over the per-step maps (``soft_values`` with a step axis)
would instead let a decision at ``t`` see later cues through ``V_{t+1}``: the fly's future, which no
observer has.

Per batch the distinct snapped cues of its episodes (about ten per episode) are planned in one batched
value iteration, and autograd carries the exact NLL's gradient through it to the networks.
"""

from __future__ import annotations

import torch

from stages.common.nav.mdp import EXIT, N_MOVES
from stages.train.data import DemoTensors
from stages.train.model import RewardModel
from stages.train.softvi import soft_values

__all__ = ["batch_keys", "causal_nll"]


def batch_keys(data: DemoTensors, idx: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``keys (B, H)``: the row of each (episode, step) among the batch's distinct (episode, cue) plans,
    and the lattice base ``(K,)`` of each plan."""
    base = data.cue_base[idx]
    lo = int(base.min())
    span = int(base.max()) - lo + 1
    code = torch.arange(idx.shape[0])[:, None] * span + (base - lo)
    uniq, keys = torch.unique(code, return_inverse=True)
    return keys, uniq % span + lo


def causal_nll(model: RewardModel, data: DemoTensors, idx: torch.Tensor) -> torch.Tensor:
    """``(B,)`` exact causal NLL of episodes ``idx`` (module doc); differentiable in the model."""
    keys, base = batch_keys(data, idx)
    r, e = model.key_maps(data, base)
    h = data.horizon
    v = soft_values(r, e, model.type_cost, h).v.flatten(2)  # (H + 1, K, S)
    rf, ef = r.flatten(1), e.flatten(1)
    steps, acts = data.steps[idx], data.acts[idx]
    valid = steps >= 0
    s = steps.clamp(min=0)
    s_next = torch.cat([s[:, 1:], torch.zeros_like(s[:, :1])], dim=1).clamp(min=0)
    t = torch.arange(h)[None, :].expand_as(s)
    r_here = rf[keys, s]
    move = r_here + model.move_cost()[acts.clamp(0, N_MOVES - 1)] + v[t + 1, keys, s_next]
    q = torch.where(acts == EXIT, r_here + ef[keys, s], move)
    return torch.where(valid, v[t, keys, s] - q, torch.zeros_like(q)).sum(dim=1)
