"""Fitting the reward model by maximum causal entropy IRL (one curriculum stage at a time).

Each epoch visits the stage's episodes once in minibatches, in an order drawn from
``np.random.default_rng([seed, stage, epoch])`` (so a resumed run repeats it exactly). For a minibatch:
rewards from the networks, soft value iteration and forward visitations without autograd, then one Adam
step on the surrogate whose gradient is the mean per-action NLL's (``stages.train.softvi``). The networks
use ``lr``, the two move-type costs ``cost_lr``.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from tqdm.auto import tqdm

from stages.train.data import DemoTensors
from stages.train.model import RewardModel
from stages.train.softvi import demo_nll, forward_visitations, soft_values, surrogate_loss

__all__ = ["FitSettings", "episode_nll", "fit_stage", "one_thread", "reward_maps"]


@contextmanager
def one_thread() -> Iterator[None]:
    """Run torch on one intra-op thread for the block (restored after): on shared cores two threads per
    process spin against each other and run about ten times slower; one thread is also deterministic."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


@dataclass(frozen=True)
class FitSettings:
    """Optimiser and MDP settings of one stage."""

    epochs: int = 100
    lr: float = 1e-3
    cost_lr: float = 5e-2
    batch_size: int = 32
    horizon: int = 48
    seed: int = 0


def reward_maps(
    model: RewardModel, data: DemoTensors, idx: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """``r, e (B, ny, nx)`` float64 of episodes ``idx`` (the networks run in float32)."""
    shape = (idx.shape[0], data.grid.ny, data.grid.nx)
    r = model.reward(data.feats_r[idx]).reshape(shape).double()
    return r, model.exit(data.feats_e[idx]).reshape(shape).double()


def episode_nll(model: RewardModel, data: DemoTensors, horizon: int, batch_size: int = 64) -> np.ndarray:
    """``(N,)`` exact NLL (moves and exit) of every episode in ``data`` under the model's soft policy."""
    out = []
    with torch.no_grad(), one_thread():
        tc = model.type_cost
        for lo in range(0, len(data), batch_size):
            idx = torch.arange(lo, min(lo + batch_size, len(data)))
            r, e = reward_maps(model, data, idx)
            sv = soft_values(r, e, tc, horizon)
            out.append(demo_nll(r, e, tc, sv, start=data.start[idx], demo=data.demo_of(idx)).numpy())
    return np.concatenate(out)


def _epoch(
    model: RewardModel, data: DemoTensors, settings: FitSettings, stage: int, *, epoch: int, opt: Any
) -> float:
    """One pass over ``data`` in seeded minibatches; the mean per-action NLL before each step."""
    order = np.random.default_rng([settings.seed, stage, epoch]).permutation(len(data))
    total, count = 0.0, 0.0
    for lo in range(0, len(order), settings.batch_size):
        idx = torch.as_tensor(order[lo : lo + settings.batch_size])
        r, e = reward_maps(model, data, idx)
        tc = model.type_cost
        with torch.no_grad():
            sv = soft_values(r.detach(), e.detach(), tc.detach(), settings.horizon)
            expected = forward_visitations(sv, e.detach(), data.start[idx])
            demo = data.demo_of(idx)
            total += float(demo_nll(r, e, tc, sv, start=data.start[idx], demo=demo).sum())
        n_act = float(data.n_actions[idx].sum())
        count += n_act
        loss = surrogate_loss(r, e, tc, expected, demo) / n_act
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    return total / count


def fit_stage(
    model: RewardModel,
    data: DemoTensors,
    settings: FitSettings,
    stage: int,
    *,
    desc: str = "train",
    progress: bool = True,
) -> list[float]:
    """Train ``model`` in place on all of ``data`` with a fresh Adam; return each epoch's NLL per action."""
    opt = torch.optim.Adam(
        [
            {"params": model.network_parameters(), "lr": settings.lr},
            {"params": [model.type_cost], "lr": settings.cost_lr},
        ]
    )
    losses: list[float] = []
    bar = tqdm(range(settings.epochs), desc=desc, unit="epoch", disable=not progress, leave=False)
    with one_thread():
        for epoch in bar:
            losses.append(_epoch(model, data, settings, stage, epoch=epoch, opt=opt))
            bar.set_postfix(nll_per_action=f"{losses[-1]:.4f}")
    return losses
