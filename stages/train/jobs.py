"""One (fold, curriculum order) as a self-contained job: train it, evaluate it on the fold's held-out people.

A fold's participants split three ways (``stages.train.cv``): ``test`` (held out, scored), ``validation``
(inside the training set: chooses the epochs of every stage and of BC) and ``train``. The stay model and
so the seconds per model step come from the job's own training episodes. The main order's jobs also train
behaviour cloning. Jobs are independent given the initial weights and run in parallel processes
(``stages.common.runner.executor``), one torch thread each; results do not depend on which process ran
which job.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from stages.common.nav.features import FeatureSpec
from stages.common.nav.mdp import Grid
from stages.train.bc import train_bc
from stages.train.curriculum import train_order
from stages.train.data import encode, seconds_per_step, stay_probability
from stages.train.demos import Demo
from stages.train.evaluate import EpisodeResult, EvalSettings, evaluate
from stages.train.fit import FitSettings
from stages.train.model import RewardModel

__all__ = ["FoldJob", "FoldOutcome", "new_model", "run_fold_job"]


@dataclass(frozen=True, kw_only=True)
class FoldJob:
    """Everything one job needs (picklable: demos, grid, settings and the initial weights as arrays)."""

    label: str
    order: str
    fold: int | None  # None: the final model (all participants but the validation ones), not scored
    train: Sequence[Demo]
    validation: Sequence[Demo]
    test: Sequence[Demo]
    grid: Grid
    spec: FeatureSpec
    hidden: tuple[int, ...]
    init: dict[str, np.ndarray]
    fit: FitSettings
    evaluation: EvalSettings
    dt: float
    folder: Path
    fingerprint: str
    with_bc: bool = False
    bc_epochs: int = 100
    progress: bool = False


@dataclass(frozen=True)
class FoldOutcome:
    """Trained weights, stage records, the fitted stay model and (scored jobs) per-episode results."""

    label: str
    order: str
    fold: int | None
    weights: dict[str, np.ndarray]
    spec: FeatureSpec
    stay_probability: float
    stages: list[dict[str, Any]]
    bc_epoch: int | None
    results: list[EpisodeResult]
    seconds: float
    resumed: list[int]


def new_model(spec: FeatureSpec, init: dict[str, np.ndarray], hidden: tuple[int, ...]) -> RewardModel:
    """A model of ``spec`` holding ``init``."""
    model = RewardModel(spec, hidden, 0)
    model.load_arrays(init, "initial weights")
    return model


def run_fold_job(job: FoldJob) -> FoldOutcome:
    """Train ``job.order`` (resuming from its checkpoints), BC for the main order, and score the fold."""
    torch.set_num_threads(1)
    start = time.perf_counter()
    horizon = job.fit.horizon
    spec = replace(job.spec, seconds_per_step=seconds_per_step(job.train, job.dt))
    train = [d for d in job.train if d.n_moves < horizon]
    val = [d for d in job.validation if d.n_moves < horizon]
    val_data = encode(val, job.grid, spec, horizon) if val else None
    result = train_order(
        job.order,
        train,
        job.grid,
        spec=spec,
        init=new_model(spec, job.init, job.hidden),
        settings=job.fit,
        folder=job.folder,
        fingerprint=f"{job.fingerprint}:{job.label}:{spec.seconds_per_step:.9f}",
        validation=val_data,
        progress=job.progress,
    )
    bc, bc_epoch = None, None
    if job.with_bc and job.test:
        bc, bc_epoch = train_bc(
            train,
            encode(train, job.grid, spec, horizon),
            hidden=job.hidden,
            epochs=job.bc_epochs,
            lr=job.fit.lr,
            seed=job.fit.seed,
            validation=(val, val_data) if val_data is not None else None,
            progress=job.progress,
        )
    results: list[EpisodeResult] = []
    if job.test:
        results = evaluate(
            result.model, job.test, encode(job.test, job.grid, spec, horizon), job.evaluation, bc
        )
    return FoldOutcome(
        label=job.label,
        order=job.order,
        fold=job.fold,
        weights=result.model.to_arrays(),
        spec=spec,
        stay_probability=stay_probability(job.train),
        stages=result.stages,
        bc_epoch=bc_epoch,
        results=results,
        seconds=time.perf_counter() - start,
        resumed=result.resumed,
    )
