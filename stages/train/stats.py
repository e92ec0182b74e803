"""Cross-validated figures: pooled means with 95% bootstrap intervals that resample participants.

A figure is a ratio of sums over episodes (``sum num / sum den``: a success rate is successes over
episodes, NLL per move is nats over decisions). Its interval resamples the participants with replacement
(each drawn person brings all their episodes), so it says how much the figure would move with other
people, the unit the folds are drawn in; paired differences resample the same people for both models.
The people are resampled in the order of their own figures (:func:`value_order`), not of their
pseudonyms, so another key gives the same interval to the last digit.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["BOOTSTRAP", "ratio_ci", "value_order"]

BOOTSTRAP = 2000


def value_order(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """The order of the people (the last axis of ``num`` and ``den``, each ``(P,)`` or ``(R, P)``) by their
    figures, the first row first: what a bootstrap draws over. People it cannot tell apart have the same
    figures, so which of them comes first changes nothing."""
    rows = np.vstack([np.atleast_2d(num), np.atleast_2d(den)])
    return np.lexsort(rows[::-1])


def ratio_ci(
    num: Mapping[str, float], den: Mapping[str, float], rng: np.random.Generator, n_boot: int = BOOTSTRAP
) -> dict[str, float | list[float] | None]:
    """``{mean, ci95: [lo, hi]}`` of ``sum num / sum den`` over participants (keys), bootstrapped."""
    people = sorted(p for p in num if den.get(p, 0) > 0)
    if not people:
        return {"mean": None, "ci95": None}
    n = np.array([num[p] for p in people], dtype=np.float64)
    d = np.array([den[p] for p in people], dtype=np.float64)
    order = value_order(n, d)
    n, d = n[order], d[order]
    picks = rng.integers(0, len(people), size=(n_boot, len(people)))
    dens = d[picks].sum(axis=1)
    stats = n[picks].sum(axis=1)[dens > 0] / dens[dens > 0]
    lo, hi = np.quantile(stats, [0.025, 0.975])
    return {"mean": round(float(n.sum() / d.sum()), 6), "ci95": [round(float(lo), 6), round(float(hi), 6)]}
