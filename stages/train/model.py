"""The reward model: r(s) = MLP(features(s, stimulus)), an exit reward e(s), and a cost per move type.

Both networks are the paper's: two hidden layers of 128 ReLU units and a linear output, in float32 (the
value iteration downstream runs in float64). Weights are
initialised from a seeded ``torch.Generator`` (PyTorch's default ``nn.Linear`` scheme: uniform in
``+-1/sqrt(fan_in)``), never from the global RNG. Move costs are one scalar per move type (straight,
diagonal); they get their own, larger learning rate (Adam moves a scalar by about ``lr`` per step).

Weights travel as plain arrays in the policy artifact's layout (``stages.common.nav.policy``):
``reward/W{i}`` ``(in, out)``, ``reward/b{i}``, ``exit/W{i}``, ``exit/b{i}``, ``move_cost`` ``(8,)``,
plus ``type_cost`` ``(2,)`` for resuming.
"""

from __future__ import annotations

import itertools

import numpy as np
import torch
from torch import nn

from stages.common.nav.mdp import MOVE_TYPE
from stages.train.errors import CheckpointError

__all__ = ["MLP", "RewardModel"]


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


class RewardModel(nn.Module):
    """State reward, exit reward and move-type costs."""

    def __init__(self, n_reward_in: int, n_exit_in: int, hidden: tuple[int, ...], seed: int) -> None:
        super().__init__()
        gen = torch.Generator().manual_seed(seed)
        self.reward = MLP(n_reward_in, hidden, gen)
        self.exit = MLP(n_exit_in, hidden, gen)
        self.type_cost = nn.Parameter(torch.zeros(2, dtype=torch.float64))
        self.move_type = torch.as_tensor(MOVE_TYPE)

    def move_cost(self) -> torch.Tensor:
        """``(8,)`` cost added to each move's reward."""
        return self.type_cost[self.move_type]

    def network_parameters(self) -> list[nn.Parameter]:
        return [*self.reward.parameters(), *self.exit.parameters()]

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The weights in the artifact layout (module doc)."""
        out: dict[str, np.ndarray] = {}
        for prefix, net in (("reward", self.reward), ("exit", self.exit)):
            for i, layer in enumerate(net.linears):
                out[f"{prefix}/W{i}"] = layer.weight.detach().numpy().T.copy()
                out[f"{prefix}/b{i}"] = layer.bias.detach().numpy().copy()
        out["move_cost"] = self.move_cost().detach().numpy().copy()
        out["type_cost"] = self.type_cost.detach().numpy().copy()
        return out

    def load_arrays(self, arrays: dict[str, np.ndarray], where: str) -> None:
        """Set the weights from :meth:`to_arrays` output; shapes must match."""
        with torch.no_grad():
            try:
                for prefix, net in (("reward", self.reward), ("exit", self.exit)):
                    for i, layer in enumerate(net.linears):
                        layer.weight.copy_(torch.as_tensor(arrays[f"{prefix}/W{i}"].T))
                        layer.bias.copy_(torch.as_tensor(arrays[f"{prefix}/b{i}"]))
                self.type_cost.copy_(torch.as_tensor(arrays["type_cost"]))
            except (KeyError, RuntimeError) as err:
                msg = f"{where}: weights do not fit this model ({err}); delete it or train with its settings"
                raise CheckpointError(msg) from err
