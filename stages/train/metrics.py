"""``RUN/metrics.json`` (schema ``miracle.metrics``): what the run measured, with its units and budget."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from stages.train.config import TrainConfig
from stages.train.demos import Demo

__all__ = ["PAPER_NOTE", "UNITS", "build_metrics", "curriculum_row"]

UNITS = {
    "nll_per_step": "nats per 0.1 s step (a stay or a move, plus the end); stay probability fit on training",
    "nll_per_move": "nats per decision (cell change or exit); uniform = ln 9",
    "success_rate": "share of held-out episodes whose rollout exits within one cell of the true goal",
    "evd": "V* - V under R* = 1[exit within one cell of the goal] - 0.01 per move (soft policy, T=1)",
    "similarity_to_human_m": "greedy path vs the human's cell path, metres (DTW mean, discrete Frechet, ADE)",
    "path_length_ratio": "path length / straight line from the start to the goal",
}
PAPER_NOTE = (
    "MEL and AL are entropies of the learned policy at the humans' states; neither looks at the human's "
    "move, so MEO measures how undecided the policy is, not how well it fits the demonstrations."
)
_ROW_KEYS = ("nll_per_step", "nll_per_move", "success_rate", "success_rate_sampled", "evd")


def curriculum_row(
    order: str, epochs: int, stages: list[dict[str, Any]], heldout: dict[str, Any]
) -> dict[str, Any]:
    """One ``curriculum`` entry: the order, its stages and its held-out figures."""
    return {
        "order": order,
        "epochs_per_stage": epochs,
        "stages": stages,
        "heldout": {k: heldout[k] for k in _ROW_KEYS},
    }


def build_metrics(
    config: TrainConfig,
    *,
    manifest_sha: str | None,
    counts: dict[str, int],
    test: Sequence[Demo],
    held: list[str],
    stay_p: float,
    type_cost: Sequence[float],
    heldout: dict[str, Any],
    rows: list[dict[str, Any]],
) -> dict[str, Any]:
    """The full metrics record."""
    budget = f"main order {config.epochs} epochs per stage"
    if config.ablation:
        budget += (
            f"; ablation rows {config.ablation_epochs} epochs per stage each, all from the same initial "
            "weights (the rows compare orders at equal budget; the main order is trained apart)"
        )
    return {
        "format": "miracle.metrics",
        "format_version": 1,
        "units": UNITS,
        "paper_objective_note": PAPER_NOTE,
        "dataset": {
            "manifest_sha256": manifest_sha,
            **counts,
            "heldout_episodes": len(test),
            "heldout_participants": held,
            "ground_truth": sorted({d.goal_source for d in test}),
        },
        "settings": {
            "features": config.features,
            "curriculum": config.curriculum,
            "epochs_per_stage": config.epochs,
            "ablation_epochs_per_stage": config.ablation_epochs if config.ablation else None,
            "lr": config.lr,
            "cost_lr": config.cost_lr,
            "batch_size": config.batch_size,
            "horizon": config.horizon,
            "dt_s": config.dt,
            "cell_size_m": config.cell_size_m,
            "stay_probability": stay_p,
            "seed": config.seed,
            "sample_temperatures": list(config.sample_temperatures),
            "budget": budget,
        },
        "move_costs": {"straight": float(type_cost[0]), "diagonal": float(type_cost[1])},
        "heldout": heldout,
        "curriculum": rows,
    }
