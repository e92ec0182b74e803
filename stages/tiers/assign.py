"""Tier of a trial number: bins over trial numbers, numbered from the latest (tier 1)."""

from __future__ import annotations

import numpy as np

from stages.tiers.config import TiersConfig
from stages.tiers.errors import TiersInputError

__all__ = ["assign_tiers", "tier_ranges"]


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


def tier_ranges(trials: list[int], config: TiersConfig) -> dict[int, list[int]]:
    """``{tier: [first trial, last trial]}`` as assigned (tiers without episodes are left out)."""
    tiers = assign_tiers(trials, config)
    out: dict[int, list[int]] = {}
    for trial, tier in zip(trials, tiers, strict=True):
        lo, hi = out.get(tier, [trial, trial])
        out[tier] = [min(lo, trial), max(hi, trial)]
    return dict(sorted(out.items()))
