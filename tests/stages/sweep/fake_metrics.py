"""Format-2 ``metrics.json`` content for a sweep point, as a seeded cross-validated run would report it.

The figures depend only on the point (so every executor gives the same table); the document passes the
``miracle.metrics`` schema, which the sweep checks at its boundary.
"""

from __future__ import annotations

from typing import Any

from stages.sweep import TrainTask

__all__ = ["fake_metrics", "figure"]


def figure(mean: float, half: float = 0.1) -> dict[str, Any]:
    return {"mean": mean, "ci95": [round(mean - half, 6), round(mean + half, 6)]}


def _fold(index: int | None, order: str) -> dict[str, Any]:
    return {
        "fold": index,
        "order": order,
        "best_epochs": [2],
        "seconds_per_step": 0.4,
        "stay_probability": 0.7,
    }


def fake_metrics(task: TrainTask) -> dict[str, Any]:
    """Metrics of ``task``'s point: IRL's success rises with the seed, ``none`` costs 0.1 nats per move."""
    p = task.point
    nll = 1.5 + 0.01 * p.seed + (0.1 if p.curriculum == "none" else 0.0)
    success = 0.5 + 0.1 * p.seed
    models = {
        "irl": {
            "success": figure(success),
            "final_distance_m": figure(0.6),
            "dtw_to_human_m": figure(0.9),
            "nll_per_move": figure(nll),
        },
        "bc": {
            "success": figure(0.25),
            "final_distance_m": figure(2.0),
            "dtw_to_human_m": figure(1.5),
            "nll_per_move": figure(2.1),
        },
        "chase": {"success": figure(0.1, 0.05), "final_distance_m": figure(1.1)},
        "running_mean": {"success": figure(0.8), "final_distance_m": figure(0.7)},
        "circle_fit": {
            "success": figure(0.9),
            "final_distance_m": figure(0.4),
            "dtw_to_human_m": figure(1.0),
        },
        "uniform": {
            "success": figure(0.0, 0.0),
            "final_distance_m": figure(3.0),
            "nll_per_move": {"mean": 2.1972245773, "ci95": None},
        },
        "humans": {"success": figure(0.75), "final_distance_m": figure(0.5)},
    }
    paired = {
        "irl-bc": {"nll_per_move": figure(nll - 2.1), "dtw_to_human_m": figure(-0.6)},
        "irl-chase": {"success": figure(success - 0.1)},
    }
    group = {"episodes": 8, "success": figure(success), "nll_per_move": figure(nll)}
    return {
        "format": "miracle.metrics",
        "format_version": 2,
        "units": {"nll_per_move": "nats per decision", "ci95": "95% bootstrap interval"},
        "dataset": {
            "manifest_sha256": None,
            "episodes": 16,
            "episodes_used": 16,
            "heldout_episodes": 16,
            "excluded": {"count": 0, "by_reason": {}, "episodes": []},
        },
        "settings": {
            "seed": p.seed,
            "curriculum": p.curriculum,
            "features": p.features,
            "stimulus": p.stimulus,
            "folds": 2,
            "success_radius_m": 0.5,
        },
        "folds": [_fold(0, p.curriculum), _fold(1, p.curriculum)],
        "final_model": _fold(None, p.curriculum),
        "heldout": {
            "nll_per_step": {"irl": nll, "bc": 1.9, "uniform": 2.1972245773},
            "nll_per_move": {"irl": nll, "bc": 2.1, "uniform": 2.1972245773},
            "success_rate": {"irl": success, "bc": 0.25, "humans": 0.75},
            "evd": {"irl": None},
        },
        "cv": {
            "folds": 2,
            "participants": 4,
            "episodes": 16,
            "stimulus": p.stimulus,
            "success_radius_m": 0.5,
            "main_order": p.curriculum,
            "models": models,
            "paired": paired,
            "curriculum": {
                p.curriculum: {
                    "all": group,
                    "by_block": {"testing": {"episodes": 8}, "training": group},
                    "by_tier": {"1": group},
                }
            },
        },
    }
