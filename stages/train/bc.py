"""Behaviour cloning baseline: the same MLP (128-128 ReLU) predicting the human's move from the same inputs.

Input at step ``t`` in cell ``s``: for the circle kinds, the cue inputs of ``s`` at ``t`` (the cue as seen
at that step's wall time, ``stages.common.nav.reward_features``) and the cell's own inputs, exactly what the
IRL reward sees; for ``sightings``, a DeepSets encoder of the same in-view sightings relative to ``s``
(:class:`SightEncoder`: the IRL reward's ``phi`` and ``tau``, trained with the classifier; flies averaged),
their counts and the wall distance, from the plan in force at ``t``; output:
logits of the 8 moves and exit, with moves into a wall masked out; loss: cross-entropy of the demonstrated
move (stays are modelled apart, as for IRL). Adam, ``lr``, minibatches drawn from
``default_rng([seed, epoch])``; with validation data the epoch with the best validation NLL is kept.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from torch import nn
from tqdm.auto import tqdm

from stages.common.nav.mdp import EXIT, N_ACTIONS
from stages.train.data import DemoTensors
from stages.train.demos import Demo
from stages.train.errors import CheckpointError
from stages.train.model import MLP
from stages.train.sightdata import SightTensors
from stages.train.sightmodel import SightingsReward

__all__ = ["BCModel", "SightEncoder", "bc_arrays", "bc_inputs", "load_bc", "new_bc", "train_bc"]


def bc_inputs(data: DemoTensors, ep: torch.Tensor, step: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
    """``(N, F)`` inputs of episodes ``ep`` at steps ``step`` in cells ``states`` (circle kinds)."""
    parts = []
    if data.spec.is_cue_network("reward"):
        parts.append(
            data.lattice.reshape(-1, data.lattice.shape[-1])[data.cue_base[ep, step] + data.cell_base[states]]
        )
    room = data.room_of[ep]
    parts += [cells[room, states] for name, cells in sorted(data.cells.items()) if name != "exit"]
    return torch.cat(parts, dim=-1)


class SightEncoder(nn.Module):
    """``(N, 2 phi_out + 3)`` BC inputs from sightings: pooled ``phi`` and counts averaged over the flies
    shown, and the wall distance of the cell (module doc)."""

    def __init__(self, reward: SightingsReward) -> None:
        super().__init__()
        self.reward = reward

    def forward(
        self, data: SightTensors, ep: torch.Tensor, step: torch.Tensor, states: torch.Tensor
    ) -> torch.Tensor:
        base = data.cue_base[ep, step]
        h = self.reward.pooled(data, base, states[:, None])[:, :, 0]  # (N, F, P)
        shown = data.shown[base].float()
        w = shown / shown.sum(dim=1, keepdim=True)
        wall = data.walls[data.plan_room[base], states]
        return torch.cat(
            [torch.einsum("nf,nfp->np", w, h), torch.einsum("nf,nfc->nc", w, data.count[base]), wall], dim=-1
        )


class BCModel:
    """A trained move classifier with the masking the MDP imposes (``encoder``: learned inputs, or None
    for the circle kinds' fixed inputs)."""

    def __init__(self, net: MLP, next_states: np.ndarray, encoder: SightEncoder | None = None) -> None:
        self.net = net
        self.encoder = encoder
        self.blocked = torch.as_tensor(
            np.concatenate([next_states < 0, np.zeros((len(next_states), 1), bool)], 1)
        )

    def features(self, data: Any, ep: torch.Tensor, step: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        if self.encoder is None:
            return bc_inputs(data, ep, step, states)
        return self.encoder(data, ep, step, states)

    def log_probs(self, feats: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        """``(N, 9)`` log-probabilities of each action at ``states`` with inputs ``feats (N, F)``."""
        logits = self.net(feats).masked_fill(self.blocked[states], float("-inf"))
        return torch.log_softmax(logits, dim=-1)

    def rollout(self, data: Any, i: int, start: int, next_states: np.ndarray) -> np.ndarray:
        """Greedy states of episode ``i`` from ``start``, each step from that step's cue, until exit."""
        path = [int(start)]
        with torch.no_grad():
            for t in range(data.horizon):
                s = torch.tensor([path[-1]])
                x = self.features(data, torch.tensor([i]), torch.tensor([t]), s)
                a = int(self.log_probs(x, s)[0].argmax())
                if a == EXIT:
                    break
                path.append(int(next_states[path[-1], a]))
        return np.asarray(path)

    def episode_nll(self, data: Any, demos: Sequence[Demo], index: int = 0) -> np.ndarray:
        """``(N,)`` NLL of each episode's moves and exit (steps past the horizon are not scored);
        ``demos`` are rows ``index, index + 1, ...`` of ``data``."""
        ep, st, step, act = (torch.as_tensor(x) for x in _pairs(demos, data.horizon))
        with torch.no_grad():
            x = self.features(data, ep + index, step, st)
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


def new_bc(data: Any, hidden: tuple[int, ...], seed: int) -> BCModel:
    """A fresh :class:`BCModel` for ``data``'s kind (DemoTensors: fixed inputs; SightTensors: the sightings
    encoder) with ``hidden`` layers, seeded."""
    encoder = None
    if isinstance(data, SightTensors):
        encoder = SightEncoder(SightingsReward(data.spec, seed + 2))
    zero = torch.tensor([0])
    probe = BCModel(MLP(1, (1,), torch.Generator().manual_seed(0)), data.grid.next_states(), encoder)
    n_in = int(probe.features(data, zero, zero, zero).shape[-1])
    return BCModel(
        MLP(n_in, hidden, torch.Generator().manual_seed(seed + 1), n_out=N_ACTIONS),
        data.grid.next_states(),
        encoder,
    )


def bc_arrays(model: BCModel) -> dict[str, np.ndarray]:
    """The model's weights as plain arrays (``net/<name>``, ``encoder/<name>``) for ``RUN/bc.npz``."""
    return {
        f"{part}/{k}": v.detach().cpu().numpy()
        for part, state in _state(model).items()
        if state is not None
        for k, v in state.items()
    }


def load_bc(arrays: dict[str, np.ndarray], data: Any, hidden: tuple[int, ...], where: str) -> BCModel:
    """A :class:`BCModel` for ``data`` holding ``arrays`` (from :func:`bc_arrays`); ``where`` names the
    file in errors."""
    model = new_bc(data, hidden, 0)
    for part, module in (("net", model.net), ("encoder", model.encoder)):
        if module is None:
            continue
        state = module.state_dict()
        got = {k[len(part) + 1 :]: v for k, v in arrays.items() if k.startswith(part + "/")}
        bad = [k for k in state if k not in got or tuple(got[k].shape) != tuple(state[k].shape)]
        if bad or len(got) != len(state):
            raise CheckpointError(
                f"{where}: BC weights do not fit this run's model ({part}: {bad or 'extra'})"
            )
        module.load_state_dict({k: torch.as_tensor(got[k]).to(state[k].dtype) for k in state})
    return model


def train_bc(
    demos: Sequence[Demo],
    data: Any,
    *,
    hidden: tuple[int, ...],
    epochs: int,
    lr: float,
    seed: int,
    validation: tuple[Sequence[Demo], Any] | None = None,
    progress: bool = True,
    batch_size: int = 512,
) -> tuple[BCModel, int]:
    """Fit :class:`BCModel` on every (state, move) pair of ``demos`` (encoded as ``data``: DemoTensors,
    or SightTensors for the sightings encoder); return it and the epoch kept (the best on
    ``validation``, else the last)."""
    model = new_bc(data, hidden, seed)
    encoder = model.encoder
    ep, st, step, act = (torch.as_tensor(x) for x in _pairs(demos, data.horizon))
    fixed = model.features(data, ep, step, st) if encoder is None else None
    params = list(model.net.parameters()) + (list(encoder.parameters()) if encoder is not None else [])
    opt = torch.optim.Adam(params, lr=lr)
    best: tuple[float, int, dict[str, Any] | None] = (float("inf"), epochs, None)
    for epoch in tqdm(
        range(epochs), desc="behaviour cloning", unit="epoch", disable=not progress, leave=False
    ):
        order = torch.as_tensor(np.random.default_rng([seed, epoch]).permutation(len(ep)))
        for lo in range(0, len(order), batch_size):
            idx = order[lo : lo + batch_size]
            x = fixed[idx] if fixed is not None else model.features(data, ep[idx], step[idx], st[idx])
            logp = model.log_probs(x, st[idx])
            loss = -logp[torch.arange(len(idx)), act[idx]].mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        if validation is not None:
            nll = float(model.episode_nll(validation[1], validation[0]).sum())
            if nll < best[0]:
                best = (nll, epoch + 1, copy.deepcopy(_state(model)))
    if best[2] is not None:
        model.net.load_state_dict(best[2]["net"])
        if model.encoder is not None:
            model.encoder.load_state_dict(best[2]["encoder"])
    return model, best[1]


def _state(model: BCModel) -> dict[str, Any]:
    enc = model.encoder.state_dict() if model.encoder is not None else None
    return {"net": model.net.state_dict(), "encoder": enc}
