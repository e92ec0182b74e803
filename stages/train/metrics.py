"""``RUN/metrics.json`` (schema ``miracle.metrics`` version 2): the cross-validated figures and the run's
budget, data counts (with the episodes left out and why) and per-fold choices."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.train.config import TrainConfig
from stages.train.demos import Demo
from stages.train.jobs import FoldOutcome
from stages.train.loading import Excluded

__all__ = ["METRICS_VERSION", "UNITS", "build_metrics"]

METRICS_VERSION = 2
UNITS = {
    "success": "share of held-out episodes whose end point lies within success_radius_m of the true goal",
    "final_distance_m": "distance from the end point (exit cell centre; humans: last position) to the goal",
    "dtw_to_human_m": "DTW (mean matched distance) between the model's cell path and the human's, metres",
    "frechet_to_human_m": "discrete Frechet distance between the model's cell path and the human's, metres",
    "nll_per_move": "nats per decision (cell change or exit) of the held-out humans; uniform = ln 9",
    "nll_per_step": "nats per 0.1 s step (a stay or a move, plus the end); stay model fit per fold",
    "ci95": "95% bootstrap interval resampling participants (2000 draws)",
    "heldout": "the cv means in the layout of metrics format 1 (read by miracle sweep)",
}


def _mean(cv: dict[str, Any], model: str, metric: str) -> float | None:
    fig = cv["models"].get(model, {}).get(metric)
    return None if fig is None else fig["mean"]


def _legacy(cv: dict[str, Any]) -> dict[str, Any]:
    """The pooled means under format 1's ``heldout`` keys."""

    def trio(metric: str) -> dict[str, float | None]:
        return {"irl": _mean(cv, "irl", metric), "bc": _mean(cv, "bc", metric), "uniform": float(np.log(9))}

    return {
        "episodes": cv["episodes"],
        "nll_per_step": trio("nll_per_step"),
        "nll_per_move": trio("nll_per_move"),
        "success_rate": {m: _mean(cv, m, "success") for m in ("irl", "bc", "humans")},
        "evd": {"irl": None},
    }


def _fold_record(o: FoldOutcome) -> dict[str, Any]:
    return {
        "fold": o.fold,
        "order": o.order,
        "test_participants": len({r.participant for r in o.results}),
        "test_episodes": len(o.results),
        "best_epochs": [s["best_epoch"] for s in o.stages],
        "epochs_chosen_on_validation": all(s.get("validation_nll_per_move") for s in o.stages),
        "bc_best_epoch": o.bc_epoch,
        "seconds_per_step": round(o.spec.seconds_per_step, 6),
        "rules": o.rules,
        "stay_probability": round(o.stay_probability, 6),
    }


def build_metrics(
    config: TrainConfig,
    *,
    manifest_sha: str | None,
    demos: Sequence[Demo],
    excluded: Sequence[Excluded],
    final: FoldOutcome,
    folds: Sequence[FoldOutcome],
    cv: dict[str, Any],
) -> dict[str, Any]:
    """The full metrics record."""
    reasons = Counter(e.reason for e in excluded)
    return {
        "format": "miracle.metrics",
        "format_version": METRICS_VERSION,
        "units": UNITS,
        "dataset": {
            "manifest_sha256": manifest_sha,
            "episodes": len(demos) + len(excluded),
            "episodes_used": len(demos),
            "heldout_episodes": cv["episodes"],
            "longer_than_horizon": sum(d.n_moves >= config.horizon for d in demos),
            "excluded": {
                "count": len(excluded),
                "by_reason": dict(sorted(reasons.items())),
                "episodes": sorted(e.episode for e in excluded),
            },
            "ground_truth": sorted({d.goal_source for d in demos}),
        },
        "settings": {
            "features": config.features,
            "stimulus": config.stimulus,
            "curriculum": config.curriculum,
            "ablation": config.ablation,
            "max_epochs_per_stage": config.epochs,
            "bc_max_epochs": config.bc_epochs,
            "folds": config.folds,
            "success_radius_m": config.success_radius_m,
            "lr": config.lr,
            "cost_lr": config.cost_lr,
            "batch_size": config.batch_size,
            "horizon": config.horizon,
            "dt_s": config.dt,
            "grid_cells": config.grid_cells,
            "fov_half_angle_deg": config.fov_deg,
            "seed": config.seed,
            "epochs_chosen_on": "validation participants inside each fold's training set (best epoch)",
        },
        "folds": [_fold_record(o) for o in folds],
        "final_model": _fold_record(final) | {"move_costs": final.weights["type_cost"].round(6).tolist()},
        "heldout": _legacy(cv),
        "cv": cv,
    }
