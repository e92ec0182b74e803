"""One curriculum order as a self-contained job: train it, evaluate it on the held-out participants.

The main order and the ablation orders are independent given the initial weights, so they run as jobs in
parallel processes (``stages.common.runner.executor``), one torch thread each (two threads per process on two
shared cores slow torch down tenfold). The main job also trains the behaviour-cloning baseline and keeps
the plans the figures need. Results do not depend on which process ran which job.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from stages.common.nav.mdp import Grid
from stages.train.bc import train_bc
from stages.train.curriculum import train_order
from stages.train.data import encode
from stages.train.demos import Demo
from stages.train.evaluate import EpisodePlans, EvalSettings, evaluate
from stages.train.fit import FitSettings
from stages.train.model import RewardModel

__all__ = ["OrderJob", "OrderOutcome", "run_order_job"]


@dataclass(frozen=True)
class OrderJob:
    """Everything one order needs (picklable: demos, grid, settings and the initial weights as arrays)."""

    order: str
    label: str
    train: Sequence[Demo]
    test: Sequence[Demo]
    grid: Grid
    kind: str
    hidden: tuple[int, ...]
    init: dict[str, np.ndarray]
    fit: FitSettings
    evaluation: EvalSettings
    folder: Path
    fingerprint: str
    with_bc: bool = False
    bc_epochs: int = 100
    progress: bool = False


@dataclass(frozen=True)
class OrderOutcome:
    """The trained weights, the stage records, the held-out figures and (main job) the plans."""

    label: str
    order: str
    weights: dict[str, np.ndarray]
    stages: list[dict[str, Any]]
    heldout: dict[str, Any]
    plans: EpisodePlans | None
    seconds: float
    resumed: list[int]


def new_model(init: dict[str, np.ndarray], hidden: tuple[int, ...]) -> RewardModel:
    """A model holding ``init`` (its input sizes read from the arrays)."""
    model = RewardModel(init["reward/W0"].shape[0], init["exit/W0"].shape[0], hidden, 0)
    model.load_arrays(init, "initial weights")
    return model


def run_order_job(job: OrderJob) -> OrderOutcome:
    """Train ``job.order`` (resuming from its checkpoints) and evaluate it."""
    torch.set_num_threads(1)
    start = time.perf_counter()
    scored = [d for d in job.test if d.n_moves < job.fit.horizon]
    result = train_order(
        job.order,
        job.train,
        job.grid,
        kind=job.kind,
        init=new_model(job.init, job.hidden),
        settings=job.fit,
        folder=job.folder,
        fingerprint=job.fingerprint,
        progress=job.progress,
        heldout=encode(scored, job.grid, job.kind) if scored else None,
    )
    bc = None
    if job.with_bc:
        bc = train_bc(
            job.train,
            encode(job.train, job.grid, job.kind),
            hidden=job.hidden,
            epochs=job.bc_epochs,
            lr=job.fit.lr,
            seed=job.fit.seed,
            progress=job.progress,
        )
    test_data = encode(job.test, job.grid, job.kind)
    heldout, plans = evaluate(result.model, job.test, test_data, job.evaluation, bc)
    return OrderOutcome(
        label=job.label,
        order=job.order,
        weights=result.model.to_arrays(),
        stages=result.stages,
        heldout=heldout,
        plans=plans if job.with_bc else None,
        seconds=time.perf_counter() - start,
        resumed=result.resumed,
    )
