"""``run(config)``: train per curriculum stage, evaluate on held-out participants, write the run folder.

``RUN/`` receives ``run.json`` + ``model.npz`` (the main order's final model, what ``miracle export``
reads), ``metrics.json`` (schema ``miracle.metrics``), ``checkpoints/<order>/stage_<k>.{npz,json}`` (and
``checkpoints/ablation-<order>/``), ``figures/*.png``, ``report.html`` and ``timing.json`` (wall-clock
seconds; not deterministic, so kept apart from the metrics).
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from schemas import validate
from stages.common.io.atomic import atomic_write_json, canonical_json
from stages.common.io.hashing import sha256_bytes, sha256_file
from stages.common.io.lock import output_lock
from stages.common.nav.mdp import Grid
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.train.config import CURRICULA, TrainConfig
from stages.train.curriculum import OrderResult
from stages.train.data import encode, stay_probability
from stages.train.demos import Demo
from stages.train.errors import DemoError
from stages.train.evaluate import EvalSettings
from stages.train.fit import FitSettings
from stages.train.jobs import OrderJob, OrderOutcome, new_model, run_order_job
from stages.train.loading import load_demos
from stages.train.metrics import build_metrics, curriculum_row
from stages.train.model import RewardModel
from stages.train.report import write_report
from stages.train.runfiles import WEIGHTS_NAME, run_spec, write_run, write_weights

__all__ = ["TrainResult", "run", "split_participants", "train_on_demos"]


@dataclass(frozen=True)
class TrainResult:
    out: Path
    metrics: dict[str, Any]


def split_participants(demos: Sequence[Demo], n_heldout: int, seed: int) -> tuple[list[str], list[str]]:
    """(train, held-out) participant pseudonyms, the held-out drawn with ``seed``."""
    people = sorted({d.participant for d in demos})
    if len(people) <= n_heldout:
        msg = f"{len(people)} participants cannot hold out {n_heldout}; lower --heldout or add participants"
        raise DemoError(msg)
    held = sorted(np.random.default_rng(seed).choice(people, size=n_heldout, replace=False).tolist())
    return [p for p in people if p not in held], held


def _fingerprint(config: TrainConfig, manifest_sha: str | None, held: list[str]) -> str:
    skip = ("dataset", "out", "progress", "resume", "figure_episodes", "workers")
    keep = {k: v for k, v in asdict(config).items() if k not in skip}
    return sha256_bytes(canonical_json({"config": keep, "data": manifest_sha, "held": held}).encode())


def _jobs(
    config: TrainConfig, train: list[Demo], test: list[Demo], grid: Grid, *, fp: str, stay_p: float
) -> list[OrderJob]:
    init = RewardModel(*_dims(train, grid, config.features), config.hidden, config.seed).to_arrays()
    ev = EvalSettings(
        config.horizon, stay_p, config.seed, config.sample_temperatures, config.samples_per_episode
    )
    ckpt = config.out / "checkpoints"

    def job(order: str, label: str, epochs: int, main: bool) -> OrderJob:
        fit = FitSettings(epochs, config.lr, config.cost_lr, config.batch_size, config.horizon, config.seed)
        return OrderJob(
            order=order,
            label=label,
            train=train,
            test=test,
            grid=grid,
            kind=config.features,
            hidden=config.hidden,
            init=init,
            fit=fit,
            evaluation=ev,
            folder=ckpt / label,
            fingerprint=fp,
            with_bc=main,
            bc_epochs=config.bc_epochs,
            progress=config.progress and main,
        )

    jobs = [job(config.curriculum, config.curriculum, config.epochs, True)]
    if config.ablation:
        for order in CURRICULA:
            if not (order == config.curriculum and config.ablation_epochs == config.epochs):
                jobs.append(job(order, f"ablation-{order}", config.ablation_epochs, False))
    return jobs


def _rows(config: TrainConfig, outcomes: list[OrderOutcome]) -> list[dict[str, Any]]:
    main = outcomes[0]
    if not config.ablation:
        return [curriculum_row(main.order, config.epochs, main.stages, main.heldout)]
    by_order = {o.order: o for o in outcomes[1:]}
    rows = []
    for order in CURRICULA:
        o = by_order.get(order, main)
        rows.append(curriculum_row(order, config.ablation_epochs, o.stages, o.heldout))
    return rows


def train_on_demos(
    config: TrainConfig, demos: Sequence[Demo], grid: Grid, manifest_sha: str | None
) -> TrainResult:
    """Everything after loading: split, curriculum training, ablation, baselines, metrics, figures."""
    train_people, held = split_participants(demos, config.heldout_participants, config.seed)
    train_all = [d for d in demos if d.participant in train_people]
    train = [d for d in train_all if d.n_moves < config.horizon]
    test = [d for d in demos if d.participant in held]
    fp = _fingerprint(config, manifest_sha, held)
    if not config.resume:
        shutil.rmtree(config.out / "checkpoints", ignore_errors=True)
    stay_p = stay_probability(train)
    jobs = _jobs(config, train, test, grid, fp=fp, stay_p=stay_p)
    outcomes = map_ordered(
        run_order_job,
        jobs,
        ExecutorSpec("local", workers=config.workers, retries=0),
        describe=lambda j: j.label,
    )
    main = outcomes[0]
    sha = write_weights(config.out / WEIGHTS_NAME, main.weights)
    training = {
        "dataset_manifest_sha256": manifest_sha,
        "curriculum": config.curriculum,
        "epochs_per_stage": config.epochs,
        "seed": config.seed,
        "train_participants": len(train_people),
        "heldout_participants": held,
    }
    write_run(
        config.out,
        run_spec(
            grid,
            kind=config.features,
            hidden=config.hidden,
            horizon=config.horizon,
            dt=config.dt,
            stay_probability=stay_p,
            weights_sha256=sha,
            training=training,
        ),
    )
    rows = _rows(config, outcomes)
    counts = {
        "episodes": len(demos),
        "train_episodes": len(train),
        "train_episodes_left_out_too_long": len(train_all) - len(train),
    }
    metrics = build_metrics(
        config,
        manifest_sha=manifest_sha,
        counts=counts,
        test=test,
        held=held,
        stay_p=stay_p,
        type_cost=main.weights["type_cost"].tolist(),
        heldout=main.heldout,
        rows=rows,
    )
    validate("miracle.metrics", metrics, str(config.out / "metrics.json"))
    atomic_write_json(config.out / "metrics.json", metrics)
    model = new_model(main.weights, config.hidden)
    assert main.plans is not None
    write_report(
        config.out,
        metrics=metrics,
        main=OrderResult(model, main.stages),
        rows=rows,
        demos=test,
        plans=main.plans,
        grid=grid,
        n_episodes=config.figure_episodes,
    )
    timing = {o.label: {"seconds": round(o.seconds, 2), "resumed_stages": o.resumed} for o in outcomes}
    atomic_write_json(config.out / "timing.json", timing)
    return TrainResult(config.out, metrics)


def _dims(demos: Sequence[Demo], grid: Grid, kind: str) -> tuple[int, int]:
    data = encode(demos[:1], grid, kind)
    return int(data.feats_r.shape[-1]), int(data.feats_e.shape[-1])


def run(config: TrainConfig) -> TrainResult:
    """Train on ``config.dataset`` (tiers assigned) into ``config.out``."""
    with output_lock(config.out):
        demos, grid = load_demos(
            config.dataset,
            cell_size_m=config.cell_size_m,
            dt=config.dt,
            workers=config.workers,
            progress=config.progress,
        )
        manifest_sha = sha256_file(config.dataset / "manifest.json")
        return train_on_demos(config, demos, grid, manifest_sha)
