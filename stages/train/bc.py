"""Behaviour cloning baseline: the same MLP (128-128 ReLU) predicting the human's move from the same inputs.

Input at step ``t`` in cell ``s``: the cue inputs of ``s`` at ``t`` (the cue as seen at that step's wall
time, ``stages.common.nav.features``) and the cell's own inputs, exactly what the IRL reward sees; output:
logits of the 8 moves and exit, with moves into a wall masked out; loss: cross-entropy of the demonstrated
move (stays are modelled apart, as for IRL). Adam, ``lr``, minibatches drawn from
``default_rng([seed, epoch])``; with validation data the epoch with the best validation NLL is kept.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np
import torch
from tqdm.auto import tqdm

from stages.common.nav.mdp import EXIT, N_ACTIONS
from stages.train.data import DemoTensors
from stages.train.demos import Demo
from stages.train.model import MLP

__all__ = ["BCModel", "bc_inputs", "train_bc"]


def bc_inputs(data: DemoTensors, ep: torch.Tensor, step: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
    """``(N, F)`` inputs of episodes ``ep`` at steps ``step`` in cells ``states``."""
    parts = []
    if data.spec.is_cue_network("reward"):
        parts.append(data.lattice[data.cue_base[ep, step] + data.cell_base[states]])
    parts += [cells[states] for name, cells in sorted(data.cells.items()) if name != "exit"]
    return torch.cat(parts, dim=-1)


class BCModel:
    """A trained move classifier with the masking the MDP imposes."""

    def __init__(self, net: MLP, next_states: np.ndarray) -> None:
        self.net = net
        self.blocked = torch.as_tensor(
            np.concatenate([next_states < 0, np.zeros((len(next_states), 1), bool)], 1)
        )

    def log_probs(self, feats: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        """``(N, 9)`` log-probabilities of each action at ``states`` with inputs ``feats (N, F)``."""
        logits = self.net(feats).masked_fill(self.blocked[states], float("-inf"))
        return torch.log_softmax(logits, dim=-1)

    def rollout(self, data: DemoTensors, i: int, start: int, next_states: np.ndarray) -> np.ndarray:
        """Greedy states of episode ``i`` from ``start``, each step from that step's cue, until exit."""
        path = [int(start)]
        with torch.no_grad():
            for t in range(data.horizon):
                s = torch.tensor([path[-1]])
                x = bc_inputs(data, torch.tensor([i]), torch.tensor([t]), s)
                a = int(self.log_probs(x, s)[0].argmax())
                if a == EXIT:
                    break
                path.append(int(next_states[path[-1], a]))
        return np.asarray(path)

    def episode_nll(self, data: DemoTensors, demos: Sequence[Demo], index: int = 0) -> np.ndarray:
        """``(N,)`` NLL of each episode's moves and exit (steps past the horizon are not scored);
        ``demos`` are rows ``index, index + 1, ...`` of ``data``."""
        ep, st, step, act = (torch.as_tensor(x) for x in _pairs(demos, data.horizon))
        with torch.no_grad():
            x = bc_inputs(data, ep + index, step, st)
            lp = self.log_probs(x, st)[torch.arange(len(ep)), act]
        return -np.bincount(ep.numpy(), weights=lp.double().numpy(), minlength=len(demos))


def _pairs(demos: Sequence[Demo], horizon: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(episode, state, step, action) of every demonstrated decision within the horizon."""
    ep, st, step, act = [], [], [], []
    for i, d in enumerate(demos):
        n = min(d.n_moves + 1, horizon)
        ep += [i] * n
        st += d.states[:n].tolist()
        step += list(range(n))
        act += [*d.moves.tolist(), EXIT][:n]
    return np.array(ep), np.array(st), np.array(step), np.array(act)


def train_bc(
    demos: Sequence[Demo],
    data: DemoTensors,
    *,
    hidden: tuple[int, ...],
    epochs: int,
    lr: float,
    seed: int,
    validation: tuple[Sequence[Demo], DemoTensors] | None = None,
    progress: bool = True,
    batch_size: int = 512,
) -> tuple[BCModel, int]:
    """Fit :class:`BCModel` on every (state, move) pair of ``demos`` (encoded as ``data``); return it and
    the epoch kept (the best on ``validation``, else the last)."""
    n_in = int(bc_inputs(data, torch.tensor([0]), torch.tensor([0]), torch.tensor([0])).shape[-1])
    model = BCModel(
        MLP(n_in, hidden, torch.Generator().manual_seed(seed + 1), n_out=N_ACTIONS), data.grid.next_states()
    )
    ep, st, step, act = (torch.as_tensor(x) for x in _pairs(demos, data.horizon))
    feats = bc_inputs(data, ep, step, st)
    opt = torch.optim.Adam(model.net.parameters(), lr=lr)
    best: tuple[float, int, dict[str, torch.Tensor] | None] = (float("inf"), epochs, None)
    for epoch in tqdm(
        range(epochs), desc="behaviour cloning", unit="epoch", disable=not progress, leave=False
    ):
        order = torch.as_tensor(np.random.default_rng([seed, epoch]).permutation(len(ep)))
        for lo in range(0, len(order), batch_size):
            idx = order[lo : lo + batch_size]
            logp = model.log_probs(feats[idx], st[idx])
            loss = -logp[torch.arange(len(idx)), act[idx]].mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        if validation is not None:
            nll = float(model.episode_nll(validation[1], validation[0]).sum())
            if nll < best[0]:
                best = (nll, epoch + 1, copy.deepcopy(model.net.state_dict()))
    if best[2] is not None:
        model.net.load_state_dict(best[2])
    return model, best[1]
