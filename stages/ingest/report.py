"""The ingest report, the manifest and the end-of-run summary (counts and pseudonyms only)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import schemas
from stages.common.io.episode_io import FORMAT_VERSION
from stages.ingest.anonymise import PSEUDONYM_HEX
from stages.ingest.kanon import Anonymity
from stages.ingest.session import SessionOutcome

__all__ = ["REPORT_PATH", "IngestResult", "build_manifest", "build_report", "tool_version"]

REPORT_PATH = "reports/ingest_report.json"


def tool_version() -> str:
    """The installed miracle-nav version (the manifest's ``tool_version``)."""
    try:
        return metadata.version("miracle-nav")
    except metadata.PackageNotFoundError:
        return "0.0.0"


def _sum_counts(dicts: Sequence[dict[str, int]]) -> dict[str, int]:
    total: Counter[str] = Counter()
    for d in dicts:
        total.update(d)
    return dict(sorted(total.items()))


def build_report(outcomes: Sequence[SessionOutcome]) -> dict[str, Any]:
    """``reports/ingest_report.json`` (schema ``miracle.ingest_report``)."""
    metas = [e.meta for o in outcomes for e in o.episodes]
    rejected = [r for o in outcomes for r in o.rejected]
    report = {
        "format_version": FORMAT_VERSION,
        "sessions": [
            o.report.as_json()
            for o in sorted(outcomes, key=lambda o: (o.report.participant, o.report.session))
        ],
        "rows": {
            "source": sum(m["rows"]["source"] for m in metas),
            "kept": sum(m["rows"]["kept"] for m in metas),
            "dropped": _sum_counts([m["rows"]["dropped"] for m in metas]),
            "repaired": _sum_counts([m["rows"]["repaired"] for m in metas]),
        },
        "goal_resolution": dict(sorted(Counter(m["goal_resolution"] for m in metas).items())),
        "rejected_by_reason": dict(sorted(Counter(r["reason"] for r in rejected).items())),
    }
    schemas.validate("miracle.ingest_report", report, REPORT_PATH)
    return report


def build_manifest(
    outcomes: Sequence[SessionOutcome],
    anonymity: Anonymity,
    *,
    k: int,
    age_band_years: int,
    ground_truth: bool,
) -> dict[str, Any]:
    """The dataset's ``manifest.json`` without ``reports`` (the writer adds it, then validates)."""
    episodes = sorted((e.entry for o in outcomes for e in o.episodes), key=lambda e: e["path"])
    rejected = sorted((r for o in outcomes for r in o.rejected), key=lambda r: (r["source"], r["reason"]))
    return {
        "format_version": FORMAT_VERSION,
        "tool_version": tool_version(),
        "anonymisation": {
            "method": "HMAC-SHA256",
            "pseudonym_hex_chars": PSEUDONYM_HEX,
            "age_band_years": age_band_years,
            "age_band_years_used": anonymity.width_used,
            "k": k,
            "quasi_identifiers": ["age_band", "gender", "degree"],
            "suppressed_participants": anonymity.suppressed,
            "steps": list(anonymity.steps),
            "free_text": "dropped",
        },
        "ground_truth": ground_truth,
        "counts": {
            "sessions": len(outcomes),
            "participants": len({e["participant"] for e in episodes}),
            "movement_files": sum(o.report.movement_files for o in outcomes),
            "episodes": len(episodes),
            "rejected": len(rejected),
            "source_rows": sum(e["source_rows"] for e in episodes),
            "kept_rows": sum(e["rows"] for e in episodes),
        },
        "episodes": episodes,
        "rejected": rejected,
    }


@dataclass(frozen=True)
class IngestResult:
    """What a run wrote: counts for the summary and the exit code (no personal data)."""

    dataset: Path
    episodes: int
    rejected: int
    sessions: int
    participants: int
    source_rows: int
    kept_rows: int
    rejected_by_reason: dict[str, int]
    goal_resolution: dict[str, int]
    stale_removed: int

    def summary(self) -> str:
        """A few lines for the terminal."""
        lines = [
            f"ingest: {self.episodes} episodes from {self.sessions} sessions "
            f"({self.participants} participants) -> {self.dataset}",
            f"  rows: {self.kept_rows} kept of {self.source_rows}; goals: "
            + (", ".join(f"{k} {v}" for k, v in self.goal_resolution.items()) or "-"),
            f"  rejected: {self.rejected}"
            + "".join(f"\n    {n} x {reason}" for reason, n in sorted(self.rejected_by_reason.items())),
        ]
        if self.stale_removed:
            lines.append(f"  removed {self.stale_removed} stale file(s) of an earlier or interrupted run")
        return "\n".join(lines)
