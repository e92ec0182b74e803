"""Demonstrations as tensors: per-episode feature maps, start states and demonstrated counts."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from stages.common.nav.mdp import MOVE_TYPE, Grid, exit_features, reward_features
from stages.train.demos import Demo
from stages.train.errors import DemoError
from stages.train.softvi import Visitations

__all__ = ["DemoTensors", "encode", "stay_probability"]


@dataclass(frozen=True)
class DemoTensors:
    """``N`` episodes on one grid: features ``(N, S, F)``, starts ``(N,)``, demo counts, action counts."""

    grid: Grid
    feats_r: torch.Tensor
    feats_e: torch.Tensor
    start: torch.Tensor
    demo: Visitations
    n_actions: torch.Tensor  # moves + the exit, per episode

    def demo_of(self, idx: torch.Tensor) -> Visitations:
        return Visitations(self.demo.states[idx], self.demo.exits[idx], self.demo.moves[idx])

    def __len__(self) -> int:
        return int(self.start.shape[0])


def encode(demos: Sequence[Demo], grid: Grid, kind: str) -> DemoTensors:
    """Stack ``demos`` (all on ``grid``) into tensors for training and evaluation."""
    if not demos:
        raise DemoError("no demonstrations to encode; check the dataset has episodes in the chosen tiers")
    n, (ny, nx) = len(demos), (grid.ny, grid.nx)
    states = np.zeros((n, grid.n_states))
    exits = np.zeros((n, grid.n_states))
    moves = np.zeros((n, 2))
    for i, d in enumerate(demos):
        if d.states.max(initial=0) >= grid.n_states:
            raise DemoError(
                f"{d.episode_id}: a state index lies outside the {nx} x {ny} grid; re-make the demo"
            )
        np.add.at(states[i], d.states, 1.0)
        exits[i, d.states[-1]] = 1.0
        np.add.at(moves[i], MOVE_TYPE[d.moves], 1.0)
    feats_r = np.stack([reward_features(grid, d.stimulus_xy, kind) for d in demos])
    feats_e = np.stack([exit_features(grid, d.stimulus_xy, kind) for d in demos])
    return DemoTensors(
        grid=grid,
        feats_r=torch.as_tensor(feats_r, dtype=torch.float32),
        feats_e=torch.as_tensor(feats_e, dtype=torch.float32),
        start=torch.as_tensor([int(d.states[0]) for d in demos], dtype=torch.long),
        demo=Visitations(
            torch.as_tensor(states.reshape(n, ny, nx)),
            torch.as_tensor(exits.reshape(n, ny, nx)),
            torch.as_tensor(moves),
        ),
        n_actions=torch.as_tensor([d.n_moves + 1 for d in demos], dtype=torch.float64),
    )


def stay_probability(demos: Sequence[Demo]) -> float:
    """Share of 0.1 s steps spent in the same cell: ``sum stays / sum steps`` (clipped into (0, 1))."""
    stays = sum(d.n_stays for d in demos)
    steps = sum(d.n_steps for d in demos)
    return float(np.clip(stays / max(steps, 1), 1e-3, 1 - 1e-3))
