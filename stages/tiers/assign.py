"""Tier of an episode: by trial number (``index``) or by its score (``quality``); tier 1 trains first.

- ``index``: bins over trial numbers, numbered from the latest (tier 1 = the latest trials: the paper's
  "best" trials if people improve; on DeFINE's design also the test block).
- ``quality``: equal-count bins over the episodes ranked by DeFINE's score (``meta["score"]``: higher is
  faster and closer), tier 1 = the highest scores, so best-first trains on the best episodes first.
  Ties keep the manifest's order; an episode without a score ranks below every scored one (counted in the
  manifest's ``tiers.unscored``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from stages.tiers.config import TiersConfig
from stages.tiers.errors import TiersInputError

__all__ = ["assign_quality_tiers", "assign_tiers", "tier_ranges"]


def _edges(config: TiersConfig, max_trial: int) -> list[int]:
    """Upper trial number of every bin but the last (earliest first)."""
    if config.edges:
        return list(config.edges)
    return [int(np.ceil(max_trial * k / config.count)) for k in range(1, config.count)]


def assign_tiers(trials: list[int], config: TiersConfig) -> list[int]:
    """Tier of each trial number (1 = the latest bin)."""
    if not trials:
        raise TiersInputError(f"{config.dataset}: the manifest lists no episodes; run `miracle ingest` first")
    if min(trials) < 1:
        raise TiersInputError(f"{config.dataset}: trial numbers must start at 1 (found {min(trials)})")
    edges = _edges(config, max(trials))
    bins = np.searchsorted(np.array(edges), np.array(trials), side="left")
    return [int(config.n_tiers - b) for b in bins]


def assign_quality_tiers(scores: Sequence[float | None], config: TiersConfig) -> list[int]:
    """Tier of each episode by score: ``config.count`` equal-count bins, 1 = the highest scores."""
    if not scores:
        raise TiersInputError(f"{config.dataset}: the manifest lists no episodes; run `miracle ingest` first")
    if all(s is None for s in scores):
        msg = f"{config.dataset}: no episode has a score; tier by trial index (--tier-by index) instead"
        raise TiersInputError(msg)
    key = [(-float(s), i) if s is not None else (np.inf, i) for i, s in enumerate(scores)]
    ranked = sorted(range(len(scores)), key=lambda i: key[i])
    tiers = [0] * len(scores)
    for rank, i in enumerate(ranked):
        tiers[i] = 1 + rank * config.count // len(scores)
    return tiers


def tier_ranges(trials: list[int], tiers: list[int]) -> dict[int, list[int]]:
    """``{tier: [first trial, last trial]}`` as assigned (tiers without episodes are left out)."""
    out: dict[int, list[int]] = {}
    for trial, tier in zip(trials, tiers, strict=True):
        lo, hi = out.get(tier, [trial, trial])
        out[tier] = [min(lo, trial), max(hi, trial)]
    return dict(sorted(out.items()))
