"""Behaviour cloning baseline: the same MLP (128-128 ReLU) predicting the human's move from the features.

Input: the state reward features of the cell (``stages.common.nav.mdp.reward_features``); output: logits of
the 8 moves and exit, with moves into a wall masked out; loss: cross-entropy of the demonstrated move
(stays are modelled apart, as for IRL). Adam, ``lr``, minibatches drawn from ``default_rng([seed, epoch])``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from tqdm.auto import tqdm

from stages.common.nav.mdp import EXIT, N_ACTIONS
from stages.train.data import DemoTensors
from stages.train.demos import Demo
from stages.train.model import MLP

__all__ = ["BCModel", "train_bc"]


class BCModel:
    """A trained move classifier with the masking the MDP imposes."""

    def __init__(self, net: MLP, next_states: np.ndarray) -> None:
        self.net = net
        self.blocked = torch.as_tensor(
            np.concatenate([next_states < 0, np.zeros((len(next_states), 1), bool)], 1)
        )

    def log_probs(self, feats: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        """``(N, 9)`` log-probabilities of each action at ``states`` with features ``feats (N, F)``."""
        logits = self.net(feats).masked_fill(self.blocked[states], float("-inf"))
        return torch.log_softmax(logits, dim=-1)

    def rollout(self, feats: torch.Tensor, start: int, next_states: np.ndarray, horizon: int) -> np.ndarray:
        """Greedy states from ``start`` until exit or ``horizon`` moves (``feats (S, F)`` of the episode)."""
        with torch.no_grad():
            best = self.log_probs(feats, torch.arange(feats.shape[0])).argmax(dim=-1).numpy()
        path = [int(start)]
        for _ in range(horizon - 1):
            a = int(best[path[-1]])
            if a == EXIT:
                break
            path.append(int(next_states[path[-1], a]))
        return np.asarray(path)


def _pairs(demos: Sequence[Demo]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ep, st, act = [], [], []
    for i, d in enumerate(demos):
        ep += [i] * (d.n_moves + 1)
        st += d.states.tolist()
        act += [*d.moves.tolist(), EXIT]
    return np.array(ep), np.array(st), np.array(act)


def train_bc(
    demos: Sequence[Demo],
    data: DemoTensors,
    *,
    hidden: tuple[int, ...],
    epochs: int,
    lr: float,
    seed: int,
    progress: bool = True,
    batch_size: int = 512,
) -> BCModel:
    """Fit :class:`BCModel` on every (state, move) pair of ``demos`` (encoded as ``data``)."""
    model = BCModel(
        MLP(data.feats_r.shape[-1], hidden, torch.Generator().manual_seed(seed + 1), n_out=N_ACTIONS),
        data.grid.next_states(),
    )
    ep, st, act = (torch.as_tensor(x) for x in _pairs(demos))
    opt = torch.optim.Adam(model.net.parameters(), lr=lr)
    for epoch in tqdm(
        range(epochs), desc="behaviour cloning", unit="epoch", disable=not progress, leave=False
    ):
        order = torch.as_tensor(np.random.default_rng([seed, epoch]).permutation(len(ep)))
        for lo in range(0, len(order), batch_size):
            idx = order[lo : lo + batch_size]
            logp = model.log_probs(data.feats_r[ep[idx], st[idx]], st[idx])
            loss = -logp[torch.arange(len(idx)), act[idx]].mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
    return model
