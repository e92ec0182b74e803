"""The reward model: r_t(s) = reward(cue inputs of s at t) + reward_cell(inputs of s), an exit reward
e_t(s) = exit(cue inputs of s at t), and a cost per move type (``stages.common.nav.reward_features`` lists
which networks a feature kind has and their inputs).

Both networks are the paper's: two hidden layers of 128 ReLU units and a linear output, in float32 (the
value iteration downstream runs in float64). Weights are
initialised from a seeded ``torch.Generator`` (PyTorch's default ``nn.Linear`` scheme: uniform in
``+-1/sqrt(fan_in)``), never from the global RNG. Move costs are one scalar per move type (straight,
diagonal) in nats per metre: a move's cost is that times its length in its room (cell size, times sqrt 2
for a diagonal), so one pair serves rooms of any size; they get their own, larger learning rate (Adam
moves a scalar by about ``lr`` per step).

A cue network runs once per batch on the lattice of cue inputs and is gathered per (episode, step,
cell) (``stages.train.data``); a per-cell network runs on the grid's cells.

Weights travel as plain arrays in the policy artifact's layout (``stages.common.nav.policy``):
``{network}/W{i}`` ``(in, out)``, ``{network}/b{i}``, ``move_cost`` ``(8,)`` (nats per metre of each
move), plus ``type_cost`` ``(2,)`` for resuming.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
import torch
from torch import nn

from stages.common.nav.mdp import MOVE_TYPE
from stages.common.nav.reward_features import NETWORKS, FeatureSpec
from stages.train.errors import CheckpointError

MOVE_LENGTH = torch.tensor([1.0, 2.0**0.5], dtype=torch.float64)
#: Initial move cost, nats per metre (every model): with zero costs a fresh planner values the many long
#: paths over stopping and the first epochs go to undoing that; -2 per metre (-1 per move in a 10 m room).
INIT_COST_PER_M = -2.0

if TYPE_CHECKING:
    from stages.train.data import DemoTensors

__all__ = [
    "MLP",
    "RewardModel",
    "Weighted",
    "costs_for",
    "gather_rooms",
    "weights_from_arrays",
    "weights_to_arrays",
]


def costs_for(type_cost: torch.Tensor, cell_m: torch.Tensor) -> torch.Tensor:
    """``(K, 2)`` nats per straight and diagonal move in rooms of cell size ``cell_m (K,)`` from the costs
    per metre ``type_cost (2,)``."""
    return type_cost[None, :] * cell_m[:, None] * MOVE_LENGTH[None, :]


def gather_rooms(net: nn.Module, table: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
    """``net`` on the rows ``rows`` (any shape; ``room * L + row``) of per-room inputs ``table (R, L, F)``,
    evaluating only the rooms the rows use."""
    size = table.shape[1]
    room = torch.div(rows, size, rounding_mode="floor")
    used = torch.unique(room)
    out = net(table[used].reshape(-1, table.shape[-1]))
    return out[torch.searchsorted(used, room) * size + rows % size]


class MLP(nn.Module):
    """``in -> hidden... -> n_out`` with ReLU between layers, seeded init."""

    def __init__(
        self, n_in: int, hidden: tuple[int, ...], generator: torch.Generator, n_out: int = 1
    ) -> None:
        super().__init__()
        self.n_out = n_out
        sizes = [n_in, *hidden, n_out]
        self.linears = [nn.Linear(a, b) for a, b in itertools.pairwise(sizes)]
        self.layers = nn.ModuleList(self.linears)
        with torch.no_grad():
            for layer in self.linears:
                bound = 1.0 / np.sqrt(layer.in_features)
                layer.weight.copy_((torch.rand(layer.weight.shape, generator=generator) * 2 - 1) * bound)
                layer.bias.copy_((torch.rand(layer.bias.shape, generator=generator) * 2 - 1) * bound)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(..., in) -> (...)`` for one output, else ``(..., n_out)``."""
        for i, layer in enumerate(self.linears):
            x = layer(x)
            if i < len(self.linears) - 1:
                x = torch.relu(x)
        return x[..., 0] if self.n_out == 1 else x


class Weighted(nn.Module):
    """A model of named MLPs (``nets``) and move costs per metre (``type_cost``), kept as plain arrays."""

    nets: nn.ModuleDict
    type_cost: nn.Parameter

    def mlps(self) -> dict[str, MLP]:
        """The networks by name."""
        return {name: net for name, net in self.nets.items() if isinstance(net, MLP)}

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The weights in the artifact layout (module doc)."""
        return weights_to_arrays(self.mlps(), self.type_cost)

    def load_arrays(self, arrays: dict[str, np.ndarray], where: str) -> None:
        """Set the weights from :meth:`to_arrays` output; shapes must match."""
        weights_from_arrays(self.mlps(), self.type_cost, arrays, where)


class RewardModel(Weighted):
    """The networks of a feature spec (module doc) and the move-type costs."""

    def __init__(self, spec: FeatureSpec, hidden: tuple[int, ...], seed: int) -> None:
        super().__init__()
        gen = torch.Generator().manual_seed(seed)
        self.spec = spec
        self.nets = nn.ModuleDict(
            {name: MLP(len(spec.inputs(name)), hidden, gen) for name in NETWORKS if spec.inputs(name)}
        )
        self.type_cost = nn.Parameter(torch.full((2,), INIT_COST_PER_M, dtype=torch.float64))
        self.move_type = torch.as_tensor(MOVE_TYPE)

    def move_cost(self) -> torch.Tensor:
        """``(8,)`` cost per metre of each move."""
        return self.type_cost[self.move_type]

    def plan_costs(self, data: DemoTensors, base: torch.Tensor) -> torch.Tensor:
        """``(K, 2)`` nats per straight / diagonal move of plans ``base`` (in their rooms)."""
        return costs_for(self.type_cost, data.cell_m[data.plan_room(base)])

    def episode_costs(self, data: DemoTensors, idx: torch.Tensor) -> torch.Tensor:
        """``(B, 2)`` nats per move type of episodes ``idx``."""
        return costs_for(self.type_cost, data.cell_m[data.room_of[idx]])

    def network_parameters(self) -> list[nn.Parameter]:
        return list(self.nets.parameters())

    def _part(self, name: str, data: DemoTensors, idx: torch.Tensor, h: int) -> torch.Tensor:
        """``(h, B, S)`` float64 output of network ``name`` for episodes ``idx`` at the first ``h`` steps."""
        net = self.nets[name]
        if self.spec.is_cue_network(name):
            return gather_rooms(net, data.lattice, data.cue_index(idx)[:, :h]).transpose(0, 1).double()
        return net(data.cells[name])[data.room_of[idx]].double().expand(h, -1, -1)

    def maps(
        self, data: DemoTensors, idx: torch.Tensor, *, static: bool = False
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``r, e (H, B, ny, nx)`` float64 of episodes ``idx`` (the networks run in float32); with
        ``static`` (a cue that never changes) one map per episode, ``(B, ny, nx)``."""
        h = 1 if static else data.horizon
        shape = (
            (idx.shape[0], data.grid.ny, data.grid.nx)
            if static
            else (h, idx.shape[0], data.grid.ny, data.grid.nx)
        )
        r = sum(self._part(n, data, idx, h) for n in ("reward", "reward_cell") if n in self.nets)
        e = self._part("exit", data, idx, h)
        return torch.as_tensor(r).reshape(shape), e.reshape(shape)

    def key_maps(self, data: DemoTensors, base: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``r, e (K, ny, nx)`` float64 for ``K`` snapped cues given by their lattice base (``cue_base``)."""
        shape = (base.shape[0], data.grid.ny, data.grid.nx)
        parts = {}
        for name, net in self.nets.items():
            if self.spec.is_cue_network(name):  # the lattice of each room used once, then gathered
                parts[name] = gather_rooms(
                    net, data.lattice, base[:, None] + data.cell_base[None, :]
                ).double()
            else:
                parts[name] = net(data.cells[name])[data.plan_room(base)].double()
        r = sum(parts[n] for n in ("reward", "reward_cell") if n in parts)
        return torch.as_tensor(r).reshape(shape), parts["exit"].reshape(shape)


def weights_to_arrays(mlps: dict[str, MLP], type_cost: torch.Tensor) -> dict[str, np.ndarray]:
    """``{name}/W{i}`` ``(in, out)``, ``{name}/b{i}``, ``move_cost (8,)`` and ``type_cost (2,)``."""
    out: dict[str, np.ndarray] = {}
    for prefix, net in mlps.items():
        for i, layer in enumerate(net.linears):
            out[f"{prefix}/W{i}"] = layer.weight.detach().numpy().T.copy()
            out[f"{prefix}/b{i}"] = layer.bias.detach().numpy().copy()
    out["move_cost"] = type_cost[torch.as_tensor(MOVE_TYPE)].detach().numpy().copy()
    out["type_cost"] = type_cost.detach().numpy().copy()
    return out


def weights_from_arrays(
    mlps: dict[str, MLP], type_cost: torch.Tensor, arrays: dict[str, np.ndarray], where: str
) -> None:
    """Set ``mlps`` and ``type_cost`` from :func:`weights_to_arrays` output; shapes must match."""
    with torch.no_grad():
        try:
            for prefix, net in mlps.items():
                for i, layer in enumerate(net.linears):
                    layer.weight.copy_(torch.as_tensor(arrays[f"{prefix}/W{i}"].T))
                    layer.bias.copy_(torch.as_tensor(arrays[f"{prefix}/b{i}"]))
            type_cost.copy_(torch.as_tensor(arrays["type_cost"]))
        except (KeyError, RuntimeError) as err:
            msg = f"{where}: weights do not fit this model ({err}); delete it or train with its settings"
            raise CheckpointError(msg) from err
