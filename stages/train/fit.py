"""Fitting the reward model by maximum causal entropy IRL (one curriculum stage at a time).

Each epoch visits the stage's episodes once in minibatches, in an order drawn from
``np.random.default_rng([seed, stage, epoch])`` (so a resumed run repeats it exactly); with ``augment``
each episode comes in one room symmetry drawn from the same generator (``stages.train.augment``).
For a minibatch:
the exact causal NLL (``stages.train.causal``: each decision from the plan that holds its own step's cue)
and one Adam step on its mean per action (the gradient from signed forward visitations). The
``schedule`` objective (one value iteration over the per-step maps; the gradient is the visitation
difference, carried by the surrogate of ``stages.train.softvi`` while the value iteration runs without
autograd) is kept for comparison: it lets decisions see later cues. The networks use ``lr``, the two
move-type costs ``cost_lr``; with ``cosine`` the networks' rate falls from ``lr`` to 0 along a half
cosine over the stage's Adam steps (fresh in every stage), the costs' rate stays.

Epochs are chosen on validation data: with ``validation`` given (participants inside the training set,
never the held-out fold), the validation NLL per move is computed after every epoch and the stage keeps
the weights of its best epoch (``epochs`` is then the most a stage trains).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from tqdm.auto import tqdm

from stages.train.causal import causal_nll, causal_surrogate
from stages.train.data import DemoTensors
from stages.train.model import RewardModel

# ``model`` / ``data`` below: a RewardModel with DemoTensors (circle, position) or a sightings / rule model
# with SightTensors (``stages.train.sightmodel``, ``sightdata``): both give key_maps and plan_costs.
from stages.train.softvi import demo_nll, forward_visitations, soft_values, surrogate_loss

__all__ = ["FitSettings", "StageFit", "episode_nll", "fit_stage", "nll_per_move", "one_thread"]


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


@dataclass(frozen=True, kw_only=True)
class FitSettings:
    """Optimiser and MDP settings of one stage (built by keyword, from ``TrainConfig.fit_settings``)."""

    epochs: int
    lr: float
    cost_lr: float
    batch_size: int
    horizon: int
    seed: int
    objective: str = "causal"
    augment: bool = False
    cosine: bool = False


@dataclass(frozen=True)
class StageFit:
    """Per-epoch training NLL per move, validation NLL per move (empty without validation), best epoch."""

    losses: list[float]
    validation: list[float]
    best_epoch: int


def schedule_nll(model: RewardModel, data: DemoTensors, idx: torch.Tensor) -> torch.Tensor:
    """``(B,)`` NLL under one value iteration over the per-step maps (``objective="schedule"``: a decision
    sees later cues through the values; kept for comparison, docs/TRAINING.md)."""
    static = data.static
    r, e = model.maps(data, idx, static=static)
    tc = model.episode_costs(data, idx)
    sv = soft_values(r, e, tc, data.horizon)
    demo = data.demo_of(idx, summed=static)
    return demo_nll(r, e, tc, sv, start=data.start[idx], demo=demo)


def episode_nll(model: Any, data: Any, objective: str = "causal", batch_size: int = 64) -> np.ndarray:
    """``(N,)`` exact NLL (moves and exit) of every episode in ``data`` under ``objective``."""
    nll = causal_nll if objective == "causal" else schedule_nll
    out = []
    with torch.no_grad(), one_thread():
        for lo in range(0, len(data), batch_size):
            out.append(nll(model, data, torch.arange(lo, min(lo + batch_size, len(data)))).numpy())
    return np.concatenate(out)


def nll_per_move(model: Any, data: Any, objective: str = "causal") -> float:
    """Summed NLL over summed actions (moves + exits) of ``data``."""
    return float(episode_nll(model, data, objective).sum() / float(data.n_actions.sum()))


def epoch_order(n: int, copies: int, seed: int, stage: int, epoch: int) -> np.ndarray:
    """The episodes of one epoch over ``n`` episodes held in ``copies`` symmetric copies each (episode-major,
    ``stages.train.augment``): a seeded permutation of the episodes, each in one seeded copy."""
    rng = np.random.default_rng([seed, stage, epoch])
    order = rng.permutation(n) * copies
    return order + rng.integers(0, copies, n) if copies > 1 else order


def _epoch(
    model: Any,
    data: Any,
    settings: FitSettings,
    stage: int,
    *,
    epoch: int,
    opt: Any,
    copies: int = 1,
    decay: Any = None,
) -> float:
    """One pass over ``data`` (one copy per episode) in seeded minibatches; the mean per-action NLL before
    each step."""
    order = epoch_order(len(data) // copies, copies, settings.seed, stage, epoch)
    total, count = 0.0, 0.0
    static = settings.objective != "causal" and data.static
    for lo in range(0, len(order), settings.batch_size):
        idx = torch.as_tensor(order[lo : lo + settings.batch_size])
        n_act = float(data.n_actions[idx].sum())
        count += n_act
        if settings.objective == "causal":
            nll, surrogate = causal_surrogate(model, data, idx)
            total += float(nll.sum())
            opt.zero_grad(set_to_none=True)
            (surrogate / n_act).backward()
            opt.step()
            if decay is not None:
                decay.step()
            continue
        r, e = model.maps(data, idx, static=static)
        tc = model.episode_costs(data, idx)
        with torch.no_grad():
            sv = soft_values(r.detach(), e.detach(), tc.detach(), data.horizon)
            expected = forward_visitations(sv, e.detach(), data.start[idx])
            demo = data.demo_of(idx, summed=static)
            total += float(demo_nll(r, e, tc, sv, start=data.start[idx], demo=demo).sum())
        loss = surrogate_loss(r, e, tc, expected, demo) / n_act
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        if decay is not None:
            decay.step()
    return total / count


def fit_stage(
    model: Any,
    data: Any,
    settings: FitSettings,
    stage: int,
    *,
    validation: Any | None = None,
    desc: str = "train",
    progress: bool = True,
    copies: int = 1,
) -> StageFit:
    """Train ``model`` in place on all of ``data`` with a fresh Adam (module doc); with ``validation`` the
    model ends with the weights of its best validation epoch. ``copies``: ``data`` holds each episode in
    that many room symmetries (episode-major), of which each epoch draws one."""
    opt = torch.optim.Adam(
        [
            {"params": model.network_parameters(), "lr": settings.lr},
            {"params": [model.type_cost], "lr": settings.cost_lr},
        ]
    )
    decay = None
    if settings.cosine:  # the networks' rate falls from lr to 0 over the stage's steps; the costs' stays
        steps = settings.epochs * -(-(len(data) // copies) // settings.batch_size)
        decay = torch.optim.lr_scheduler.LambdaLR(
            opt, [lambda k: 0.5 * (1.0 + math.cos(math.pi * min(k, steps) / steps)), lambda _: 1.0]
        )
    losses: list[float] = []
    val: list[float] = []
    best: tuple[float, int, dict[str, torch.Tensor] | None] = (float("inf"), settings.epochs, None)
    bar = tqdm(range(settings.epochs), desc=desc, unit="epoch", disable=not progress, leave=False)
    with one_thread():
        for epoch in bar:
            losses.append(
                _epoch(model, data, settings, stage, epoch=epoch, opt=opt, copies=copies, decay=decay)
            )
            if validation is not None:
                val.append(nll_per_move(model, validation, settings.objective))
                if val[-1] < best[0]:
                    best = (val[-1], epoch + 1, copy.deepcopy(model.state_dict()))
            bar.set_postfix(nll_per_action=f"{losses[-1]:.4f}")
    if best[2] is not None:
        model.load_state_dict(best[2])
    return StageFit(losses, val, best[1])
