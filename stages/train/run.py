"""``run(config)``: cross-validated training and evaluation over participants, and the final model.

``RUN/`` receives ``run.json`` + ``model.npz`` (the final model: every participant but one validation
fold, which chose its epochs; what ``miracle export`` reads), ``metrics.json`` (schema
``miracle.metrics``: the ``cv`` section holds every figure with its interval), checkpoints per job under
``checkpoints/<label>/stage_<k>.{npz,json}``, ``scores.json`` (every held-out episode's figures per model
and repeat: schema ``miracle.scores``), ``figures/*.png``, ``report.html`` and ``timing.json``
(wall-clock seconds; not deterministic, so kept apart from the metrics).

**The pseudonym key does not reach the model.** A new key renames the people, and so reorders the
manifest and the sorted pseudonyms. Training draws its minibatches from the episodes in the order of their
content (:func:`stages.train.demos.content_order`), the folds and the final model's validation people are
layout groups drawn with ``--fold-seed`` (:mod:`stages.train.cv`), and the intervals resample people in
the order of their figures: the same data under another key gives the same ``model.npz`` bytes and the same
figures (tested). Only data without layout ids (folds by person) leaves the key a say, and the record says
so.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from schemas import validate
from stages.common.io.atomic import atomic_write_json, canonical_json
from stages.common.io.hashing import sha256_bytes, sha256_file
from stages.common.io.lock import output_lock
from stages.common.nav.mdp import Grid
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.train.config import CURRICULA, TrainConfig
from stages.train.cv import (
    Fold,
    final_split,
    key_decides,
    layout_of,
    layouts_held_out,
    plan_folds,
    scores_record,
    summarise,
)
from stages.train.demos import Demo, content_order
from stages.train.jobs import FoldJob, FoldOutcome, run_fold_job
from stages.train.kinds import new_reward
from stages.train.loading import Excluded, load_demos
from stages.train.metrics import build_metrics
from stages.train.report import write_report
from stages.train.runfiles import WEIGHTS_NAME, run_spec, write_run, write_weights

__all__ = ["TrainResult", "plan_jobs", "run", "train_on_demos"]

FINAL = "final"
RULES_FILE = "rules.json"  # the final model's fitted rules, their scalars (stages.train.score)
BC_FILE = (
    "bc.npz"  # the final model's behaviour cloning, trained on the same participants (stages.train.score)
)
SCORES_FILE = "scores.json"  # every held-out episode's figures per model and repeat (stages.train.cv)


@dataclass(frozen=True)
class TrainResult:
    out: Path
    metrics: dict[str, Any]


def _fingerprint(config: TrainConfig, manifest_sha: str | None) -> str:
    # ``repeats`` only adds jobs: a job's folds depend on fold_seed and its repeat index, not the count
    skip = ("dataset", "out", "progress", "resume", "figure_episodes", "workers", "executor", "repeats")
    keep = {k: v for k, v in asdict(config).items() if k not in skip}
    return sha256_bytes(canonical_json({"config": keep, "data": manifest_sha}).encode())


def _orders(config: TrainConfig) -> list[str]:
    rest = [o for o in CURRICULA if o != config.curriculum] if config.ablation else []
    return [config.curriculum, *rest]


def _plan_jobs(config: TrainConfig, demos: Sequence[Demo], grid: Grid, fp: str) -> list[FoldJob]:
    """The final model's job, then one job per (order, fold), main order first."""
    spec = config.feature_spec()
    init = new_reward(spec, config.hidden, config.seed).to_arrays()
    people = sorted({d.participant for d in demos})

    def part(names: tuple[str, ...]) -> list[Demo]:
        return [d for d in demos if d.participant in set(names)]

    def job(order: str, fold: Fold, label: str) -> FoldJob:
        main = order == config.curriculum
        return FoldJob(
            label=label,
            order=order,
            fold=None if fold.index < 0 else fold.index,
            train=part(fold.train),
            validation=part(fold.validation),
            test=part(fold.test),
            grid=grid,
            spec=spec,
            hidden=config.hidden,
            init=init,
            fit=config.fit_settings(),
            evaluation=config.eval_settings(),
            dt=config.dt,
            folder=config.out / "checkpoints" / label,
            fingerprint=fp,
            with_bc=main and config.baselines,
            bc_epochs=config.bc_epochs,
            progress=config.progress and main and fold.index <= 0,
        )

    final = final_split(people, config.folds, layouts=_layouts(demos), seed=config.fold_seed)
    jobs = [job(config.curriculum, final, FINAL)]
    for order in _orders(config):
        for fold in _cv_folds(config, demos):
            where = f"repeat-{fold.repeat}/" if fold.repeat else ""
            jobs.append(job(order, fold, f"{order}/{where}fold-{fold.index}"))
    return jobs


def plan_jobs(
    config: TrainConfig, demos: Sequence[Demo], grid: Grid, manifest_sha: str | None = None
) -> list[FoldJob]:
    """The jobs :func:`train_on_demos` runs on ``demos`` (in any order), as it plans them: the episodes in
    content order, the final model's job first, then one per (order, fold), main order and repeat 0 first;
    ``manifest_sha`` (the dataset manifest's SHA-256, as :func:`run` passes it) completes the fingerprint
    the jobs' checkpoints carry."""
    return _plan_jobs(config, content_order(demos), grid, _fingerprint(config, manifest_sha))


def _layouts(demos: Sequence[Demo]) -> dict[str, set[str | None]]:
    out: dict[str, set[str | None]] = {}
    for d in demos:
        out.setdefault(d.participant, set()).add(layout_of(d.info))
    return out


def _cv_folds(config: TrainConfig, demos: Sequence[Demo]) -> list[Fold]:
    """Every repeat's folds, holding layouts out (``stages.train.cv``)."""
    people, layouts = sorted({d.participant for d in demos}), _layouts(demos)
    return [
        f
        for r in range(config.repeats)
        for f in plan_folds(people, config.folds, layouts=layouts, repeat=r, seed=config.fold_seed)
    ]


def _folding(config: TrainConfig, demos: Sequence[Demo]) -> dict[str, Any]:
    """How the folds were drawn (``cv.repeats`` in metrics.json)."""
    layouts = _layouts(demos)
    return {
        "fold_seed": config.fold_seed,
        "layouts_unseen": layouts_held_out(layouts, layouts, config.folds),
        "layouts": len({x for v in layouts.values() for x in v if x is not None}),
        "participants_without_layout": len(key_decides(layouts, layouts)),
        "test_participants": [
            [list(f.test) for f in _cv_folds(config, demos) if f.repeat == r] for r in range(config.repeats)
        ],
    }


def _run_jobs(config: TrainConfig, jobs: list[FoldJob]) -> list[FoldOutcome]:
    engine = ExecutorSpec(config.executor, workers=config.workers, retries=0)
    return map_ordered(run_fold_job, jobs, engine, describe=lambda j: j.label)


def _write_model(
    config: TrainConfig, final: FoldOutcome, grid: Grid, manifest_sha: str | None, job: FoldJob
) -> None:
    sha = write_weights(config.out / WEIGHTS_NAME, final.weights)
    training = {
        "dataset_manifest_sha256": manifest_sha,
        "curriculum": config.curriculum,
        "max_epochs_per_stage": config.epochs,
        "best_epochs": [s["best_epoch"] for s in final.stages],
        "seed": config.seed,
        "train_participants": len({d.participant for d in job.train}),
        "validation": (
            "fold 0 of the first cross-validation draw (layout groups, --fold-seed) chose the epochs; "
            "every other participant trained"
        ),
        # the people this model never trained on (the Go1 stage replays their trials as unseen humans)
        "held_out_participants": sorted({d.participant for d in job.validation}),
    }
    spec = run_spec(
        grid,
        spec=final.spec,
        hidden=config.hidden,
        horizon=config.horizon,
        dt=config.dt,
        stay_probability=final.stay_probability,
        weights_sha256=sha,
        training=training,
    )
    write_run(config.out, spec)
    if final.bc_weights is not None:
        write_weights(config.out / BC_FILE, final.bc_weights)
    else:
        (config.out / BC_FILE).unlink(missing_ok=True)  # a run without baselines keeps no stale BC
    rules = {name: rec["scalars"] for name, rec in sorted(final.rules.items())}
    atomic_write_json(
        config.out / RULES_FILE, {"format": "miracle.rules", "format_version": 1, "rules": rules}
    )


def _rule_nll(outcomes: Sequence[FoldOutcome]) -> dict[str, float]:
    """Each rule's training NLL per move, the mean over the jobs (folds and repeats) that fitted it."""
    per: dict[str, list[float]] = {}
    for o in outcomes:
        for name, rec in o.rules.items():
            per.setdefault(name, []).append(float(rec["train_nll_per_move"]))
    return {k: round(sum(v) / len(v), 6) for k, v in sorted(per.items())}


def best_rule(outcomes: Sequence[FoldOutcome]) -> str | None:
    """The rule with the lowest mean training NLL per move over the folds (never the held-out people); the
    oracle (given the goal) is a reference, not a rule one could use, so it is never the best rule."""
    means = {k: v for k, v in _rule_nll(outcomes).items() if k != "oracle_goal"}
    return min(means, key=lambda k: (means[k], k)) if means else None


def train_on_demos(
    config: TrainConfig,
    demos: Sequence[Demo],
    grid: Grid,
    manifest_sha: str | None,
    excluded: Sequence[Excluded] = (),
) -> TrainResult:
    """Everything after loading: folds, training, baselines, metrics, the final model, figures."""
    if not config.resume:
        shutil.rmtree(config.out / "checkpoints", ignore_errors=True)
    demos = content_order(demos)  # jobs, metrics and figures: the key renames people, it cannot reorder these
    jobs = _plan_jobs(config, demos, grid, _fingerprint(config, manifest_sha))  # as plan_jobs, sorted once
    outcomes = _run_jobs(config, jobs)
    final, scored = outcomes[0], outcomes[1:]
    _write_model(config, final, grid, manifest_sha, jobs[0])
    by_order: dict[str, list[list[tuple[Any, float]]]] = {}
    repeats = [f.repeat for _ in _orders(config) for f in _cv_folds(config, demos)]  # as _plan_jobs
    for repeat, o in zip(repeats, scored, strict=True):
        per_repeat = by_order.setdefault(o.order, [[] for _ in range(config.repeats)])
        per_repeat[repeat].extend((r, o.stay_probability) for r in o.results)
    people = sorted({d.participant for d in demos})
    cv = summarise(
        by_order,
        main=config.curriculum,
        folds=config.folds,
        participants=len(people),
        stimulus=config.stimulus,
        radius=config.success_radius_m,
        seed=config.seed,
        folding=_folding(config, demos),
        best_rule=best_rule(main_outcomes := [o for o in scored if o.order == config.curriculum]),
    )
    cv["rules_train_nll_per_move"] = _rule_nll(main_outcomes)
    metrics = build_metrics(
        config, manifest_sha=manifest_sha, demos=demos, excluded=excluded, final=final, folds=scored, cv=cv
    )
    validate("miracle.metrics", metrics, str(config.out / "metrics.json"))
    atomic_write_json(config.out / "metrics.json", metrics)
    scores = scores_record(by_order[config.curriculum], features=config.features, stimulus=config.stimulus)
    validate("miracle.scores", scores, str(config.out / SCORES_FILE))
    atomic_write_json(config.out / SCORES_FILE, scores)
    main = [o for o in scored if o.order == config.curriculum]
    write_report(
        config.out,
        metrics=metrics,
        final=final,
        hidden=config.hidden,
        folds=main,
        demos=demos,
        grid=grid,
        n_episodes=config.figure_episodes,
    )
    timing = {o.label: {"seconds": round(o.seconds, 2), "resumed_stages": o.resumed} for o in outcomes}
    atomic_write_json(config.out / "timing.json", timing)
    return TrainResult(config.out, metrics)


def run(config: TrainConfig) -> TrainResult:
    """Train on ``config.dataset`` (tiers assigned) into ``config.out``."""
    with output_lock(config.out):
        demos, grid, excluded = load_demos(
            config.dataset,
            cells=config.grid_cells,
            view=config.feature_spec().sightings.view,
            dt=config.dt,
            workers=config.workers,
            progress=config.progress,
        )
        manifest_sha = sha256_file(config.dataset / "manifest.json")
        return train_on_demos(config, demos, grid, manifest_sha, excluded)
