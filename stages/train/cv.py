"""Cross-validation over participants: the folds' three-way splits and the ``cv`` section of metrics.json.

Folds are ``stages.common.io.splits.participant_folds`` (also shipped in the dataset's ``splits.json``):
fold ``i`` is held out (test); fold ``i + 1`` (cyclically) is the validation set that chooses epochs;
the rest trains (with only two folds there is no room for validation: every stage then trains its full
epochs, and the fold record says so). Every participant is held out exactly once. Figures pool the
episodes of all folds and carry a 95% bootstrap interval over participants (``stages.train.stats``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.common.io.splits import participant_folds
from stages.train.evaluate import MODELS, EpisodeResult
from stages.train.stats import ratio_ci

__all__ = ["METRICS", "PAIRS", "Fold", "final_split", "plan_folds", "summarise"]

#: Figures per model (a model reports those it defines).
METRICS = (
    "success",
    "final_distance_m",
    "dtw_to_human_m",
    "frechet_to_human_m",
    "nll_per_move",
    "nll_per_step",
)
#: Paired differences (model a minus model b, same episodes).
PAIRS = (("irl", "bc"), ("irl", "chase"), ("irl", "circle_fit"))


@dataclass(frozen=True)
class Fold:
    """Participants of one fold's test, validation and training parts."""

    index: int
    test: tuple[str, ...]
    validation: tuple[str, ...]
    train: tuple[str, ...]


def plan_folds(participants: Iterable[str], k: int) -> list[Fold]:
    """``k`` folds (module doc)."""
    folds = participant_folds(participants, k)
    out = []
    for i in range(k):
        val = (i + 1) % k if k > 2 else i
        train = tuple(sorted(p for j, f in enumerate(folds) if j not in (i, val) for p in f))
        out.append(Fold(i, tuple(folds[i]), tuple(folds[val]) if k > 2 else (), train))
    return out


def final_split(participants: Iterable[str], k: int) -> Fold:
    """The exported model's split: no test part, fold 0 chooses the epochs, everyone else trains."""
    folds = participant_folds(participants, k)
    return Fold(-1, (), tuple(folds[0]), tuple(sorted(p for f in folds[1:] for p in f)))


Scored = tuple[EpisodeResult, float]  # an episode's results and its fold's stay probability


def _term(metric: str, model: str, r: EpisodeResult, p_stay: float) -> tuple[float, float] | None:
    """(numerator, denominator) of one episode for one figure, None where undefined."""
    m = r.models.get(model, {})
    if metric in ("nll_per_move", "nll_per_step"):
        nll = m.get("nll")
        if nll is None or not r.scored_nll:
            return None
        if metric == "nll_per_move":
            return nll, r.n_actions
        if model == "uniform":
            return float(np.log(9)) * (r.n_steps + 1), r.n_steps + 1
        return r.n_stays * -np.log(p_stay) + r.n_actions * -np.log1p(-p_stay) + nll, r.n_steps + 1
    value = m.get(metric)
    return None if value is None else (float(value), 1.0)


def _sums(
    scored: Sequence[Scored], term: Callable[[EpisodeResult, float], tuple[float, float] | None]
) -> tuple[dict[str, float], dict[str, float]]:
    num: dict[str, float] = {}
    den: dict[str, float] = {}
    for r, p in scored:
        t = term(r, p)
        if t is not None:
            num[r.participant] = num.get(r.participant, 0.0) + t[0]
            den[r.participant] = den.get(r.participant, 0.0) + t[1]
    return num, den


def model_figures(scored: Sequence[Scored], model: str, rng: np.random.Generator) -> dict[str, Any]:
    """Every defined figure of ``model`` with its interval."""
    out = {}
    for metric in METRICS:

        def term(r: EpisodeResult, p: float, metric: str = metric) -> tuple[float, float] | None:
            return _term(metric, model, r, p)

        num, den = _sums(scored, term)
        if den:
            out[metric] = ratio_ci(num, den, rng)
    return out


def paired(
    a: Sequence[Scored], b: Sequence[Scored], ma: str, mb: str, rng: np.random.Generator
) -> dict[str, Any]:
    """``a``'s model ``ma`` minus ``b``'s model ``mb`` on the episodes both define, per figure."""
    by_id = {r.episode_id: (r, p) for r, p in b}
    out = {}
    for metric in METRICS:

        def term(r: EpisodeResult, p: float, metric: str = metric) -> tuple[float, float] | None:
            other = by_id.get(r.episode_id)
            ta = _term(metric, ma, r, p)
            tb = None if other is None else _term(metric, mb, *other)
            return None if ta is None or tb is None else (ta[0] - tb[0], ta[1])

        num, den = _sums(a, term)
        if den:
            out[metric] = ratio_ci(num, den, rng)
    return out


def quantiles(scored: Sequence[Scored], model: str) -> dict[str, float] | None:
    values = [
        r.models[model]["final_distance_m"]
        for r, _ in scored
        if "final_distance_m" in r.models.get(model, {})
    ]
    if not values:
        return None
    qs = np.quantile(values, [0.1, 0.25, 0.5, 0.75, 0.9])
    return {k: round(float(v), 4) for k, v in zip(("p10", "p25", "median", "p75", "p90"), qs, strict=True)}


def _groups(scored: Sequence[Scored], key: Callable[[EpisodeResult], str]) -> dict[str, list[Scored]]:
    out: dict[str, list[Scored]] = {}
    for item in scored:
        out.setdefault(key(item[0]), []).append(item)
    return dict(sorted(out.items()))


def curriculum_figures(scored: Sequence[Scored], rng: np.random.Generator) -> dict[str, Any]:
    """IRL's success and NLL per move over all episodes, per DeFINE block and per tier."""
    pick = ("success", "nll_per_move")

    def figs(items: Sequence[Scored]) -> dict[str, Any]:
        full = model_figures(items, "irl", rng)
        return {k: full[k] for k in pick if k in full} | {"episodes": len(items)}

    return {
        "all": figs(scored),
        "by_block": {k: figs(v) for k, v in _groups(scored, lambda r: r.block or "none").items()},
        "by_tier": {k: figs(v) for k, v in _groups(scored, lambda r: str(r.tier)).items()},
    }


def summarise(
    orders: dict[str, list[Scored]],
    *,
    main: str,
    folds: int,
    participants: int,
    stimulus: str,
    radius: float,
    seed: int,
) -> dict[str, Any]:
    """The ``cv`` section: every model of the main order's folds, paired differences, curriculum orders."""
    rng = np.random.default_rng([seed, 2024])
    scored = orders[main]
    models = {m: model_figures(scored, m, rng) for m in MODELS}
    pairs = {f"{a}-{b}": paired(scored, scored, a, b, rng) for a, b in PAIRS}
    if "none" in orders:
        for order, items in orders.items():
            if order != "none":
                pairs[f"{order}-none"] = paired(items, orders["none"], "irl", "irl", rng)
    return {
        "folds": folds,
        "participants": participants,
        "episodes": len(scored),
        "stimulus": stimulus,
        "success_radius_m": radius,
        "main_order": main,
        "models": {m: v for m, v in models.items() if v},
        "final_distance_quantiles_m": {m: q for m in MODELS if (q := quantiles(scored, m)) is not None},
        "paired": pairs,
        "curriculum": {order: curriculum_figures(items, rng) for order, items in orders.items()},
    }
