"""Cross-validation over participants: repeated folds that hold layouts out; metrics.json's ``cv`` section.

**Folds** (:func:`plan_folds`, drawn by :func:`stages.common.io.splits.layout_folds`; repeat 0 with the
default ``fold_seed`` is what ``splits.json`` ships): participants who share a layout (``meta["layout"]``:
the goals and starts shown; :func:`layout_of`) form one group, so no test person's layout is ever in
training. Groups are named by their sorted layout ids (a function of the goals, never of the pseudonym
key), ordered by that name, shuffled with ``default_rng([fold_seed, repeat])`` and dealt one by one into
the fold with the fewest participants so far: the assignment depends on the study seed and the repeat
index only, so a new key gives the same folds (as pseudonyms renamed). Only an episode without any layout
(no goals recorded) falls back to its participant as the group, named by the pseudonym: then the key still
decides who lands where, and the ``cv.repeats`` record says so; with fewer layout groups than folds
(everyone in one fixed layout) the folds cannot hold layouts out and fall back to single participants
(``layouts_unseen: false``). Fold ``i`` is held out (test); fold ``i + 1`` (cyclically) is the validation
set that chooses epochs; the rest trains (with only two folds every stage trains its full epochs). Every
participant is held out exactly once per repeat.

**Repeats**: the whole K-fold is run ``repeats`` times with other fold draws. Each figure is the mean over
repeats of the figure pooled over a repeat's folds; its 95% interval resamples participants (the same
draw for every repeat, a drawn person bringing all their episodes: :func:`repeated_ratio_ci`); the spread
between repeats (``cv.repeats.spread``: each repeat's figure, min and max) says how much the fold draw
moves it. With one repeat this is exactly the pooled figure of :func:`stages.train.stats.ratio_ci`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.common.io.splits import (
    DEFAULT_FOLD_SEED,
    Layouts,
    key_decides,
    layout_folds,
    layout_of,
    layouts_held_out,
)
from stages.train.errors import TrainConfigError
from stages.train.evaluate import MODELS, EpisodeResult
from stages.train.stats import BOOTSTRAP, value_order

__all__ = [
    "METRICS",
    "PAIRS",
    "Fold",
    "final_split",
    "key_decides",
    "layout_of",
    "layouts_held_out",
    "plan_folds",
    "repeated_ratio_ci",
    "repeats_from_record",
    "scores_record",
    "summarise",
]

#: Figures per model (a model reports those it defines).
METRICS = (
    "success",
    "final_distance_m",
    "dtw_to_human_m",
    "frechet_to_human_m",
    "nll_per_move",
    "nll_per_step",
    "strategy_success",
    "strategy_distance_m",
)
#: Paired differences (model a minus model b, same episodes).
PAIRS = (("irl", "bc"), ("irl", "rule_circle_fit"))


@dataclass(frozen=True)
class Fold:
    """Participants of one fold's test, validation and training parts (``repeat``: which K-fold draw)."""

    index: int
    test: tuple[str, ...]
    validation: tuple[str, ...]
    train: tuple[str, ...]
    repeat: int = 0


def plan_folds(
    participants: Iterable[str],
    k: int,
    *,
    layouts: Layouts | None = None,
    repeat: int = 0,
    seed: int = DEFAULT_FOLD_SEED,
) -> list[Fold]:
    """``k`` folds of repeat ``repeat`` (module doc; :func:`stages.common.io.splits.layout_folds`);
    ``layouts``: each participant's layout ids."""
    if k < 2:
        raise TrainConfigError(f"--folds {k}: need at least 2 folds")
    people = sorted(set(participants))
    if len(people) < k:
        raise TrainConfigError(f"{len(people)} participants cannot fill {k} folds; use --folds {len(people)}")
    parts = layout_folds(people, k, layouts=layouts or {}, repeat=repeat, seed=seed).folds
    out = []
    for i in range(k):
        val = (i + 1) % k if k > 2 else i
        train = tuple(sorted(p for j, f in enumerate(parts) if j not in (i, val) for p in f))
        validation = parts[val] if k > 2 else ()
        out.append(Fold(i, parts[i], validation, train, repeat))
    return out


def final_split(
    participants: Iterable[str],
    k: int,
    *,
    layouts: Layouts | None = None,
    seed: int = DEFAULT_FOLD_SEED,
) -> Fold:
    """The exported model's split: no test part; the test part of fold 0 of repeat 0
    (:func:`plan_folds`: layout groups drawn with ``seed``, so a new key gives the same people) chooses the
    epochs and is the people the Go1 stage replays; everyone else trains."""
    people = sorted(set(participants))
    held = plan_folds(people, k, layouts=layouts, repeat=0, seed=seed)[0].test
    return Fold(-1, (), held, tuple(p for p in people if p not in set(held)))


Scored = tuple[EpisodeResult, float]  # an episode's results and its fold's stay probability
Repeats = Sequence[Sequence[Scored]]  # per repeat, every held-out episode of its folds
Term = Callable[[EpisodeResult, float], tuple[float, float] | None]


def repeated_ratio_ci(
    parts: Sequence[tuple[Mapping[str, float], Mapping[str, float]]],
    rng: np.random.Generator,
    n_boot: int = BOOTSTRAP,
) -> tuple[dict[str, Any], list[float]]:
    """``({mean, ci95}, per-repeat figures)`` of the mean over repeats of ``sum num / sum den``; the
    interval resamples participants, the same draw for every repeat (module doc)."""
    people = sorted({p for num, den in parts for p in num if den.get(p, 0) > 0})
    if not people:
        return {"mean": None, "ci95": None}, []
    n = np.array([[num.get(p, 0.0) for p in people] for num, _ in parts], dtype=np.float64)
    d = np.array([[den.get(p, 0.0) for p in people] for _, den in parts], dtype=np.float64)
    order = value_order(n, d)
    n, d = n[:, order], d[:, order]
    live = d.sum(axis=1) > 0
    n, d = n[live], d[live]
    each = n.sum(axis=1) / d.sum(axis=1)
    picks = rng.integers(0, len(people), size=(n_boot, len(people)))
    dens = d[:, picks].sum(axis=2)  # (R, B)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = n[:, picks].sum(axis=2) / dens
    ok = np.all(dens > 0, axis=0)
    lo, hi = np.quantile(ratios[:, ok].mean(axis=0), [0.025, 0.975])
    figure = {"mean": round(float(each.mean()), 6), "ci95": [round(float(lo), 6), round(float(hi), 6)]}
    return figure, [round(float(x), 6) for x in each]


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


def _sums(scored: Sequence[Scored], term: Term) -> tuple[dict[str, float], dict[str, float]]:
    num: dict[str, float] = {}
    den: dict[str, float] = {}
    for r, p in scored:
        t = term(r, p)
        if t is not None:
            num[r.participant] = num.get(r.participant, 0.0) + t[0]
            den[r.participant] = den.get(r.participant, 0.0) + t[1]
    return num, den


class Figures:
    """Collects figures and, beside them, each figure's per-repeat values (the spread between repeats)."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.spread: dict[str, dict[str, dict[str, Any]]] = {}

    def _add(self, out: dict[str, Any], metric: str, parts: list[Any], name: str | None) -> None:
        if any(den for _, den in parts):
            out[metric], each = repeated_ratio_ci(parts, self.rng)
            if name is not None and each:
                row = {"per_repeat": each, "min": min(each), "max": max(each)}
                self.spread.setdefault(name, {})[metric] = row

    def model(self, repeats: Repeats, model: str, name: str | None = None) -> dict[str, Any]:
        """``{metric: {mean, ci95}}`` of every figure ``model`` defines; spreads recorded under ``name``."""
        out: dict[str, Any] = {}
        for metric in METRICS:
            self._add(out, metric, [_sums(scored, _model_term(metric, model)) for scored in repeats], name)
        return out

    def paired(self, a: Repeats, b: Repeats, ma: str, mb: str, name: str | None = None) -> dict[str, Any]:
        """``a``'s model ``ma`` minus ``b``'s model ``mb`` on the episodes both define, per figure
        (repeat by repeat: ``a[r]`` pairs with ``b[r]``)."""
        out: dict[str, Any] = {}
        twins = [{x.episode_id: (x, p) for x, p in rb} for rb in b]
        for metric in METRICS:
            parts = [_sums(ra, _paired_term(metric, ma, mb, t)) for ra, t in zip(a, twins, strict=True)]
            self._add(out, metric, parts, name)
        return out


def _model_term(metric: str, model: str) -> Term:
    def term(r: EpisodeResult, p: float) -> tuple[float, float] | None:
        return _term(metric, model, r, p)

    return term


def _paired_term(metric: str, ma: str, mb: str, other: Mapping[str, Scored]) -> Term:
    def term(r: EpisodeResult, p: float) -> tuple[float, float] | None:
        twin = other.get(r.episode_id)
        ta = _term(metric, ma, r, p)
        tb = None if twin is None else _term(metric, mb, *twin)
        return None if ta is None or tb is None else (ta[0] - tb[0], ta[1])

    return term


def quantiles(repeats: Repeats, model: str) -> dict[str, float] | None:
    values = [
        r.models[model]["final_distance_m"]
        for scored in repeats
        for r, _ in scored
        if "final_distance_m" in r.models.get(model, {})
    ]
    if not values:
        return None
    qs = np.quantile(values, [0.1, 0.25, 0.5, 0.75, 0.9])
    return {k: round(float(v), 4) for k, v in zip(("p10", "p25", "median", "p75", "p90"), qs, strict=True)}


def _split(repeats: Repeats, key: Callable[[EpisodeResult], str]) -> dict[str, list[list[Scored]]]:
    out: dict[str, list[list[Scored]]] = {}
    for r, scored in enumerate(repeats):
        for item in scored:
            out.setdefault(key(item[0]), [[] for _ in repeats])[r].append(item)
    return dict(sorted(out.items()))


def curriculum_figures(repeats: Repeats, figs: Figures) -> dict[str, Any]:
    """IRL's success and NLL per move over all episodes, per DeFINE block and per tier."""
    pick = ("success", "nll_per_move")

    def some(items: Repeats) -> dict[str, Any]:
        full = figs.model(items, "irl")
        return {k: full[k] for k in pick if k in full} | {"episodes": len(items[0])}

    return {
        "all": some(repeats),
        "by_block": {k: some(v) for k, v in _split(repeats, lambda r: r.block or "none").items()},
        "by_tier": {k: some(v) for k, v in _split(repeats, lambda r: str(r.tier)).items()},
    }


def summarise(
    orders: Mapping[str, Repeats],
    *,
    main: str,
    folds: int,
    participants: int,
    stimulus: str,
    radius: float,
    seed: int,
    folding: Mapping[str, Any] | None = None,
    best_rule: str | None = None,
) -> dict[str, Any]:
    """The ``cv`` section: every model of the main order's folds, paired differences, curriculum orders,
    and (``repeats``) how the folds were drawn and each figure's spread between repeats."""
    figs = Figures(np.random.default_rng([seed, 2024]))
    repeats = orders[main]
    models = {m: figs.model(repeats, m, m) for m in MODELS}
    pairs = {f"{a}-{b}": figs.paired(repeats, repeats, a, b, f"{a}-{b}") for a, b in PAIRS}
    if best_rule is not None:  # named by the training folds' NLL (stages.train.run)
        pairs["irl-best_rule"] = figs.paired(repeats, repeats, "irl", f"rule_{best_rule}", "irl-best_rule")
    if "none" in orders:
        for order, items in orders.items():
            if order != "none":
                pairs[f"{order}-none"] = figs.paired(items, orders["none"], "irl", "irl")
    curriculum = {order: curriculum_figures(items, figs) for order, items in orders.items()}
    return {
        "folds": folds,
        "participants": participants,
        "episodes": len(repeats[0]),
        "stimulus": stimulus,
        "success_radius_m": radius,
        "main_order": main,
        "best_rule": best_rule,
        "models": {m: v for m, v in models.items() if v},
        "final_distance_quantiles_m": {m: q for m in MODELS if (q := quantiles(repeats, m)) is not None},
        "paired": pairs,
        "curriculum": curriculum,
        "repeats": {"count": len(repeats), **(folding or {}), "spread": figs.spread},
    }


SCORES_FORMAT = "miracle.scores"


def scores_record(repeats: Repeats, **about: Any) -> dict[str, Any]:
    """Every held-out episode's figures per model and repeat (``RUN/scores.json``, schema
    ``miracle.scores``): what every figure above is computed from, so figures of other runs on the same
    episodes can be paired (the study's ``irl-irl_circle``)."""
    rows = []
    for repeat, scored in enumerate(repeats):
        for r, p in scored:
            models = {
                m: {k: round(float(v), 6) for k, v in figs.items() if v is not None}
                for m, figs in sorted(r.models.items())
            }
            rows.append(
                {
                    "repeat": repeat,
                    "episode": r.episode_id,
                    "participant": r.participant,
                    "block": r.block,
                    "scenario": r.scenario,
                    "tier": r.tier,
                    "scored_nll": r.scored_nll,
                    "n_actions": r.n_actions,
                    "n_steps": r.n_steps,
                    "n_stays": r.n_stays,
                    "stay_probability": round(float(p), 9),
                    "models": models,
                }
            )
    head = {"format": SCORES_FORMAT, "format_version": 1, "repeats": len(repeats)}
    return head | dict(about) | {"episodes": rows}


def repeats_from_record(record: Mapping[str, Any]) -> list[list[Scored]]:
    """The :data:`Repeats` of a :func:`scores_record` (paths are not kept)."""
    out: list[list[Scored]] = [[] for _ in range(int(record["repeats"]))]
    for row in record["episodes"]:
        res = EpisodeResult(
            episode_id=row["episode"],
            participant=row["participant"],
            block=row["block"],
            scenario=row["scenario"],
            tier=row["tier"],
            scored_nll=row["scored_nll"],
            n_actions=row["n_actions"],
            n_steps=row["n_steps"],
            n_stays=row["n_stays"],
            models={m: dict(v) for m, v in row["models"].items()},
        )
        out[int(row["repeat"])].append((res, float(row["stay_probability"])))
    return out
