"""The sightings reward in torch: DeepSets over each fly's in-view sightings, combined over flies.

The maths and inputs are ``stages.common.nav.reward`` (its :func:`reward_maps` is the numpy
forward the robot runs; a test holds the two equal): per plan ``k``, fly ``f`` and cell ``s``, with
``w = softmax_i(tau(times_i))``, ``h = [sum_i w_i phi(s - p_i), std_w phi(s - p_i)]``, ``[r_f, e_f] =
rho(h, count_f)``, ``r = logsumexp_f
r_f + wall(d_wall)``, ``e = logsumexp_f e_f`` over the flies shown. ``phi`` runs once per batch on the
offset lattice of each room the batch uses and is gathered per (plan, fly, sighting, cell); the cost is
``K x F x M x S`` gathered vectors of ``phi_out`` numbers per batch and ``rho`` on ``K x F x S`` rows.
Move costs: two scalars per metre, as the other models. No circle fit or other estimator is computed
anywhere on this path (``tests/stages/train/test_sightmodel.py``).

Weights in the artifact layout: ``phi/``, ``tau/``, ``rho/``, ``wall/`` ``W{i}`` ``(in, out)``, ``b{i}``;
``move_cost (8,)`` (per metre), ``type_cost (2,)``.
"""

from __future__ import annotations

import torch
from torch import nn

from stages.common.nav.mdp import MOVE_TYPE
from stages.common.nav.reward import STD_EPS, SightingSpec
from stages.train.model import INIT_COST_PER_M, MLP, Weighted, costs_for, gather_rooms
from stages.train.sightdata import SightTensors

__all__ = ["SIGHT_NETWORKS", "SightingsReward"]

SIGHT_NETWORKS = ("phi", "tau", "rho", "wall")
_WALL_HIDDEN = (16,)


class SightingsReward(Weighted):
    """The networks of :class:`SightingSpec` and the move costs per metre (module doc)."""

    def __init__(self, spec: SightingSpec, seed: int) -> None:
        super().__init__()
        gen = torch.Generator().manual_seed(seed)
        self.spec = spec
        self.nets = nn.ModuleDict(
            {
                "phi": MLP(3, spec.phi_hidden, gen, n_out=spec.phi_out),
                "tau": MLP(2, spec.tau_hidden, gen),
                "rho": MLP(2 * spec.phi_out + 2, spec.rho_hidden, gen, n_out=2),
                "wall": MLP(1, _WALL_HIDDEN, gen),
            }
        )
        with torch.no_grad():  # start from a flat reward (r = e = 0): the first epochs learn, not unlearn
            for name in ("rho", "wall"):
                last = self.mlps()[name].linears[-1]
                last.weight.zero_()
                last.bias.zero_()
        self.type_cost = nn.Parameter(torch.full((2,), INIT_COST_PER_M, dtype=torch.float64))
        self.move_type = torch.as_tensor(MOVE_TYPE)

    def network_parameters(self) -> list[nn.Parameter]:
        return list(self.nets.parameters())

    def plan_costs(self, data: SightTensors, base: torch.Tensor) -> torch.Tensor:
        """``(K, 2)`` nats per straight / diagonal move of plans ``base``."""
        return costs_for(self.type_cost, data.plan_cell_m(base))

    def pooled(self, data: SightTensors, base: torch.Tensor, cells: torch.Tensor) -> torch.Tensor:
        """``(K, F, C, 2 phi_out)`` each fly's pooled ``phi`` (weighted mean and standard deviation) at
        cells ``cells (K, C)`` of plans ``base``."""
        rows = data.rows[base][:, :, :, None] + data.cells[cells][:, None, None, :]  # (K, F, M, C)
        if rows.numel() < data.table.shape[1] * 4:  # few rows (BC): phi on them directly
            feats = self.nets["phi"](data.table.reshape(-1, data.table.shape[-1])[rows])
        else:  # phi once per room used, gathered
            feats = gather_rooms(self.nets["phi"], data.table, rows)  # (K, F, M, C, P)
        mask = data.mask[base]
        logits = self.nets["tau"](data.tf[base]).masked_fill(~mask, float("-inf"))
        w = torch.softmax(logits, dim=-1).nan_to_num(0.0)  # a fly without sightings: all zero
        mean = torch.einsum("kfm,kfmcp->kfcp", w, feats)
        var = torch.einsum("kfm,kfmcp->kfcp", w, feats * feats) - mean * mean
        return torch.cat([mean, torch.sqrt(var.clamp_min(0.0) + STD_EPS)], dim=-1)

    def fly_outputs(self, data: SightTensors, base: torch.Tensor, cells: torch.Tensor) -> torch.Tensor:
        """``(K, F, C, 2)`` ``rho``'s ``[r_f, e_f]`` per fly at cells ``cells (K, C)``."""
        h = self.pooled(data, base, cells)
        count = data.count[base][:, :, None, :].expand(*h.shape[:3], 2)
        return self.nets["rho"](torch.cat([h, count], dim=-1))

    def key_maps(self, data: SightTensors, base: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``r, e (K, ny, nx)`` float64 of plans ``base``."""
        k, s = base.shape[0], data.grid.n_states
        cells = torch.arange(s)[None, :].expand(k, s)
        out = self.fly_outputs(data, base, cells).double()
        shown = data.shown[base][:, :, None]
        r_f = out[..., 0].masked_fill(~shown, float("-inf"))
        e_f = out[..., 1].masked_fill(~shown, float("-inf"))
        wall = self.nets["wall"](data.walls).double()[data.plan_room[base]]  # (K, S)
        r = torch.logsumexp(r_f, dim=1) + wall
        e = torch.logsumexp(e_f, dim=1)
        shape = (k, data.grid.ny, data.grid.nx)
        return r.reshape(shape), e.reshape(shape)
