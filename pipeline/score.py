"""Wiring of ``miracle score RUN DATASET --out FILE``: a trained run's models scored on another dataset.

The training stage scores the run's models (contract D: IRL, BC, the fitted rules, uniform; the humans'
own figures beside them) on every episode of ``DATASET`` with its ground truth where the dataset has one;
here the per-episode figures become the record ``miracle.score``: per model NLL per move, final distance,
success, DTW to the human (mean and a 95% interval over the dataset's participants; with one participant
the interval is that person's figure), the number of ``episodes`` and ``participants``, and every episode's
figures (``per_episode``, as ``RUN/scores.json``). Nothing is fitted or chosen on ``DATASET``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from schemas import validate
from schemas.errors import ConfigError
from stages.common.io.hashing import sha256_file
from stages.train.cv import Figures, scores_record

__all__ = ["SCORE_FORMAT", "score_run"]

SCORE_FORMAT = "miracle.score"
#: The figures ``miracle score`` reports per model.
FIGURES = ("nll_per_move", "final_distance_m", "success", "dtw_to_human_m", "strategy_success")


def _scored(run: Path, dataset: Path, *, workers: int, progress: bool) -> tuple[list[Any], float]:
    """The training stage's per-episode results of every model of ``run`` on ``dataset`` (contract D)."""
    from stages.train.score import score_dataset  # noqa: PLC0415 (torch: only when scoring)

    results, stay = score_dataset(run, dataset, workers=workers, progress=progress)
    return list(results), float(stay)


def score_run(run: Path, dataset: Path, *, workers: int = 1, progress: bool = True) -> dict[str, Any]:
    """The ``miracle.score`` record of ``run``'s models on ``dataset`` (module doc)."""
    run, dataset = Path(run), Path(dataset)
    for need in (run / "run.json", dataset / "manifest.json"):
        if not need.is_file():
            raise ConfigError(f"{need}: missing; give a `miracle train` run and a `miracle ingest` dataset")
    results, stay = _scored(run, dataset, workers=workers, progress=progress)
    if not results:
        raise ConfigError(f"{dataset}: no episode could be scored (see its ingest report)")
    repeats = [[(r, stay) for r in results]]
    figs = Figures(np.random.default_rng([0, 11]))
    names = sorted({m for r in results for m in r.models})
    models = {m: {k: v for k, v in figs.model(repeats, m).items() if k in FIGURES} for m in names}
    record = {
        "format": SCORE_FORMAT,
        "format_version": 1,
        "run": run.name,
        "run_weights_sha256": sha256_file(run / "model.npz") if (run / "model.npz").is_file() else None,
        "dataset_manifest_sha256": sha256_file(dataset / "manifest.json"),
        "episodes": len(results),
        "participants": len({r.participant for r in results}),
        "models": {m: v for m, v in models.items() if v},
        "per_episode": scores_record(repeats)["episodes"],
    }
    validate(SCORE_FORMAT, record, f"score of {run} on {dataset}")
    return record
