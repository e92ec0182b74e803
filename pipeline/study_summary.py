"""The study's figures: one population's ``summary.json`` entry from its training runs' ``scores.json``.

A population is trained twice on the same folds (``stages.train.cv``: the folds depend on the fold seed and
the repeat only, so both runs hold out the same people): ``irl`` (the default features) and, for the
``irl_circle`` ablation, ``--features circle``. Every figure is the mean over the CV repeats with a 95%
interval resampling participants (``stages.train.cv.Figures``); paired differences are taken episode by
episode within each repeat. ``best_rule`` is the run's own choice (``metrics.json`` ``cv.best_rule``: the
fitted rule with the lowest NLL on the training folds, never the held-out people). Only for a run that does
not name one, it falls back to the rule with the lowest held-out NLL per move (or, without any likelihood,
the highest held-out success; the oracle excluded): that picks the strongest rule to compare against, so it
favours the rule, and no setting of any model is chosen by it (``best_rule_source`` says which).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from stages.train.cv import Figures, Repeats

__all__ = ["METRICS", "PAIRS", "best_rule", "population_summary", "summary_record"]

#: Figures of the study's tables (``summary.json`` ``models.<model>.<metric>``).
METRICS = ("nll_per_move", "success", "strategy_success", "dtw_to_human_m", "final_distance_m")
#: The paired differences every population reports.
PAIRS = ("irl-bc", "irl-best_rule", "irl-irl_circle")
_WALKERS = ("circle_fit", "running_mean", "chase")  # today's hand-made walkers (no likelihood)
SUMMARY_FORMAT = "miracle.study_summary"


def _order(model: str) -> tuple[int, str]:
    """Report order: irl, irl_circle, bc, the rules, other walkers, uniform, humans."""
    first = {"irl": 0, "irl_circle": 1, "bc": 2, "uniform": 8, "humans": 9}
    return first.get(model, 3 if model.startswith("rule_") else 5), model


def _keep(figs: Mapping[str, Any]) -> dict[str, Any]:
    return {m: figs[m] for m in METRICS if m in figs}


def best_rule(models: Mapping[str, Mapping[str, Any]]) -> str | None:
    """The rule to beat (module doc), or ``None`` when the run has no rule at all."""

    def mean(name: str, metric: str) -> float | None:
        fig = models.get(name, {}).get(metric)
        return None if fig is None else fig["mean"]

    fitted = [m for m in models if m.startswith("rule_") and m != "rule_oracle_goal"]
    scored = [m for m in fitted if mean(m, "nll_per_move") is not None]
    if scored:
        return min(scored, key=lambda m: (mean(m, "nll_per_move"), m))
    walkers = [m for m in (*fitted, *_WALKERS) if mean(m, "success") is not None]
    return max(walkers, key=lambda m: (mean(m, "success"), m)) if walkers else None


def population_summary(
    main: Repeats,
    circle: Repeats | None,
    *,
    participants: int,
    folds: int,
    strategy: str,
    seed: int = 0,
    rule: str | None = None,
) -> dict[str, Any]:
    """One population's entry of ``summary.json`` (module doc); ``rule``: the run's ``best_rule``."""
    figs = Figures(np.random.default_rng([seed, 17]))
    names = sorted({m for scored in main for r, _ in scored for m in r.models})
    models = {m: _keep(figs.model(main, m, m)) for m in names}
    if circle is not None:
        models["irl_circle"] = _keep(figs.model(circle, "irl", "irl_circle"))
    models = {m: models[m] for m in sorted(models, key=_order) if models[m]}
    source = "training folds (the run's cv.best_rule)"
    if rule is None or rule not in models or rule == "rule_oracle_goal":
        rule, source = best_rule(models), "held-out figures (the run names no best rule)"
    paired: dict[str, Any] = {"irl-bc": _keep(figs.paired(main, main, "irl", "bc", "irl-bc"))}
    if rule is not None:
        paired["irl-best_rule"] = _keep(figs.paired(main, main, "irl", rule, "irl-best_rule"))
    if circle is not None:
        paired["irl-irl_circle"] = _keep(figs.paired(main, circle, "irl", "irl", "irl-irl_circle"))
    spread = {
        name: {m: row for m, row in rows.items() if m in METRICS}
        for name, rows in figs.spread.items()
        if name in ("irl", "irl_circle", "bc", rule, *PAIRS)
    }
    return {
        "strategy": strategy,
        "participants": participants,
        "episodes": len(main[0]),
        "repeats": len(main),
        "folds": folds,
        "layouts_unseen": True,  # the caller sets the run's own record (cv.repeats.layouts_unseen)
        "best_rule": rule,
        "best_rule_source": source if rule is not None else None,
        "models": models,
        "paired": {k: v for k, v in paired.items() if v},
        "spread_between_repeats": spread,
    }


def summary_record(
    populations: Mapping[str, Any], *, settings: Mapping[str, Any], notes: Sequence[str] = ()
) -> dict[str, Any]:
    """The whole ``summary.json`` (schema ``miracle.study_summary``)."""
    return {
        "format": SUMMARY_FORMAT,
        "format_version": 1,
        "metrics": list(METRICS),
        "settings": dict(settings),
        "notes": list(notes),
        "populations": dict(populations),
    }
