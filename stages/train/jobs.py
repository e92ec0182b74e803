"""One (fold, curriculum order) as a self-contained job: train it, evaluate it on the fold's held-out people.

A fold's participants split three ways (``stages.train.cv``): ``test`` (held out, scored), ``validation``
(inside the training set: chooses the epochs of every stage and of BC) and ``train``. The stay model and so
the seconds per model step come from the job's own training episodes. The main order's jobs also train
behaviour cloning (the final job's is kept: ``RUN/bc.npz``) and fits every hand-written rule
(``stages.train.rules``: four scalars each, by the same causal likelihood on the job's training episodes,
epochs chosen on its validation episodes); each rule's training NLL per move is kept, so the best rule is
named by the training folds. Jobs are independent given the initial weights and run in parallel processes
(``stages.common.runner.executor``), one torch thread each; results do not depend on which process ran which
job.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.train.augment import symmetric_copies
from stages.train.bc import BCModel, bc_arrays, train_bc
from stages.train.curriculum import train_order
from stages.train.data import seconds_per_step, stay_probability
from stages.train.demos import Demo
from stages.train.evaluate import EpisodeResult, EvalSettings, evaluate
from stages.train.fit import FitSettings, fit_stage, nll_per_move
from stages.train.kinds import encode_for, encode_rules, new_reward
from stages.train.rules import RULES, RuleModel

__all__ = [
    "RULE_BATCH",
    "RULE_EPOCHS",
    "RULE_LR",
    "FoldJob",
    "FoldOutcome",
    "fit_rules",
    "job_bc",
    "new_model",
    "run_fold_job",
]

#: Most epochs, learning rate and minibatch of a rule's four scalars (the best validation epoch is kept);
#: small batches give the scalars enough Adam steps on a small training fold at the same cost per epoch.
RULE_EPOCHS, RULE_LR, RULE_BATCH = 4, 0.1, 8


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
    rules: dict[str, dict[str, Any]] = field(default_factory=dict)
    bc_weights: dict[str, np.ndarray] | None = None


def new_model(spec: FeatureSpec, init: dict[str, np.ndarray], hidden: tuple[int, ...]) -> Any:
    """A model of ``spec`` holding ``init``."""
    model = new_reward(spec, hidden, 0)
    model.load_arrays(init, "initial weights")
    return model


def fit_rules(
    train: Any, validation: Any | None, fit: FitSettings, rules: Sequence[str] = RULES
) -> tuple[dict[str, RuleModel], dict[str, dict[str, Any]]]:
    """Every rule fitted on ``train`` (SightTensors), epochs chosen on ``validation``; the models and a
    record per rule (its scalars, best epoch, training NLL per move)."""
    settings = replace(
        fit, epochs=RULE_EPOCHS, lr=RULE_LR, cost_lr=RULE_LR, batch_size=RULE_BATCH, cosine=False
    )
    models, records = {}, {}
    for name in rules:
        model = RuleModel(name)
        run = fit_stage(model, train, settings, stage=0, validation=validation, progress=False)
        models[name] = model
        records[name] = {
            "train_nll_per_move": round(nll_per_move(model, train), 6),
            "best_epoch": run.best_epoch,
            "scalars": {k: np.round(v, 6).reshape(-1).tolist() for k, v in model.to_arrays().items()},
        }
    return models, records


def job_bc(
    job: FoldJob,
    spec: FeatureSpec,
    train: Sequence[Demo],
    validation: tuple[Sequence[Demo], Any] | None,
    *,
    progress: bool | None = None,
) -> tuple[BCModel, int]:
    """The job's behaviour cloning and its best epoch: ``train`` (the job's episodes within the horizon) in
    their symmetry copies when the fit augments, chosen on ``validation`` (episodes, their encoding)."""
    bc_train = symmetric_copies(train, job.grid)[0] if job.fit.augment else train
    return train_bc(
        bc_train,
        encode_for(bc_train, job.grid, spec, job.fit.horizon),
        hidden=job.hidden,
        epochs=job.bc_epochs,
        lr=job.fit.lr,
        seed=job.fit.seed,
        validation=validation,
        progress=job.progress if progress is None else progress,
    )


def run_fold_job(job: FoldJob) -> FoldOutcome:
    """Train ``job.order`` (resuming from its checkpoints), BC for the main order, and score the fold."""
    torch.set_num_threads(1)
    start = time.perf_counter()
    horizon = job.fit.horizon
    spec = replace(job.spec, seconds_per_step=seconds_per_step(job.train, job.dt))
    train = [d for d in job.train if d.n_moves < horizon]
    val = [d for d in job.validation if d.n_moves < horizon]
    val_data = encode_for(val, job.grid, spec, horizon) if val else None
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
    rules: dict[str, RuleModel] = {}
    rule_records: dict[str, dict[str, Any]] = {}
    if job.with_bc and (job.test or job.fold is None):  # the final model's rules go to RUN/rules.json
        sight_val = encode_rules(val, job.grid, spec, horizon) if val else None
        rules, rule_records = fit_rules(encode_rules(train, job.grid, spec, horizon), sight_val, job.fit)
    if job.with_bc and (job.test or job.fold is None):  # the final model's BC goes to RUN/bc.npz
        bc, bc_epoch = job_bc(job, spec, train, (val, val_data) if val_data is not None else None)
    results: list[EpisodeResult] = []
    if job.test:
        test_rules = encode_rules(job.test, job.grid, spec, horizon) if rules else None
        results = evaluate(
            result.model,
            job.test,
            encode_for(job.test, job.grid, spec, horizon),
            job.evaluation,
            bc,
            rules={name: (m, test_rules) for name, m in rules.items()},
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
        rules=rule_records,
        bc_weights=bc_arrays(bc) if bc is not None and job.fold is None else None,
    )
