"""The numbers of the dataset card, computed from ``manifest.json`` and the episodes' metadata records.

Nothing here is typed by hand: every count, share and range in the card comes from :func:`card_facts`.
Quasi-identifier counts are per participant (not per episode), as the k-anonymity was applied.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from statistics import median
from typing import Any

__all__ = ["CardFacts", "card_facts"]


@dataclass(frozen=True)
class CardFacts:
    """Aggregates of one dataset for the card (counts are ``{value: count}``, sorted by value)."""

    episodes: int
    participants: int
    sessions: int
    by_block: dict[str, int]
    by_tier: dict[str, int]
    episodes_per_participant: tuple[int, int]
    source_rows: int
    kept_rows: int
    dropped: dict[str, int]
    repaired: dict[str, int]
    duration_total_s: float
    duration_median_s: float
    duration_range_s: tuple[float, float]
    scenarios: dict[str, int]
    locomotion: dict[str, int]
    source_formats: dict[str, int]
    goal_resolution: dict[str, int]
    stimulus_rows: int
    stimulus_missing_episodes: int
    walls_removed_episodes: int
    incomplete_sessions_episodes: int
    ground_truth: bool
    rejected: dict[str, int]
    reports: tuple[str, ...]
    age_bands: dict[str, int]
    genders: dict[str, int]
    degrees: dict[str, int]
    anonymisation: dict[str, Any]
    tiers: dict[str, Any] | None
    format_version: int
    tool_version: str


def _counts(values: list[Any], missing: str = "unknown") -> dict[str, int]:
    return dict(sorted(Counter(missing if v is None else str(v) for v in values).items()))


def _sum_reasons(dicts: list[dict[str, int]]) -> dict[str, int]:
    total: Counter[str] = Counter()
    for d in dicts:
        total.update(d)
    return dict(sorted((k, v) for k, v in total.items() if v))


def card_facts(manifest: dict[str, Any], metas: list[dict[str, Any]]) -> CardFacts:
    """Aggregate ``manifest`` and the decoded ``episode`` records ``metas`` (one per manifest episode)."""
    entries = manifest["episodes"]
    if len(metas) != len(entries):
        msg = f"card_facts: {len(metas)} metadata records for {len(entries)} manifest episodes"
        raise ValueError(msg)
    per_participant = Counter(e["participant"] for e in entries)
    durations = [float(e["duration_s"]) for e in entries] or [0.0]
    first_meta: dict[str, dict[str, Any]] = {}
    for meta in metas:
        first_meta.setdefault(meta["participant"], meta)
    qis = [m["quasi_identifiers"] for m in first_meta.values()]
    return CardFacts(
        episodes=len(entries),
        participants=len(per_participant),
        sessions=len({(e["participant"], e["session"]) for e in entries}),
        by_block=_counts([e["block_name"] for e in entries]),
        by_tier=_counts([e["tier"] if e["tier"] is not None else "unassigned" for e in entries]),
        episodes_per_participant=(
            min(per_participant.values(), default=0),
            max(per_participant.values(), default=0),
        ),
        source_rows=sum(int(e["source_rows"]) for e in entries),
        kept_rows=sum(int(e["rows"]) for e in entries),
        dropped=_sum_reasons([m["rows"]["dropped"] for m in metas]),
        repaired=_sum_reasons([m["rows"]["repaired"] for m in metas]),
        duration_total_s=sum(durations),
        duration_median_s=float(median(durations)),
        duration_range_s=(min(durations), max(durations)),
        scenarios=_counts([m["scenario"] for m in metas]),
        locomotion=_counts([m["locomotion"] for m in metas]),
        source_formats=_counts([m["source_format"] for m in metas]),
        goal_resolution=_counts([m["goal_resolution"] for m in metas]),
        stimulus_rows=sum(int(m["stimulus"]["rows"]) for m in metas),
        stimulus_missing_episodes=sum(1 for m in metas if int(m["stimulus"]["rows"]) == 0),
        walls_removed_episodes=sum(1 for m in metas if not m["walls_present"]),
        incomplete_sessions_episodes=sum(1 for m in metas if not m["session_complete"]),
        ground_truth=bool(manifest["ground_truth"]),
        rejected=_counts([r["reason"] for r in manifest["rejected"]]),
        reports=tuple(r["path"] for r in manifest.get("reports", [])),
        age_bands=_counts([q["age_band"] for q in qis], "withheld"),
        genders=_counts([q["gender"] for q in qis], "withheld"),
        degrees=_counts([q["degree"] for q in qis], "withheld"),
        anonymisation=dict(manifest["anonymisation"]),
        tiers=manifest.get("tiers"),
        format_version=int(manifest["format_version"]),
        tool_version=str(manifest["tool_version"]),
    )
