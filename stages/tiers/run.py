"""``run(config)``: assign tiers, write them into the manifest, report the tiers, write ``splits.json``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from stages.common.io.atomic import atomic_write_bytes, atomic_write_json
from stages.common.io.episode_io import read_manifest, write_manifest
from stages.common.io.hashing import sha256_file
from stages.common.io.lock import output_lock
from stages.common.io.splits_file import SPLITS_FILE, splits_record
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.tiers.assign import assign_quality_tiers, assign_tiers, tier_ranges
from stages.tiers.config import TiersConfig
from stages.tiers.summary import format_table, load_episode_summary, paths_png, tier_table

__all__ = ["REPORT_JSON", "REPORT_PNG", "TiersResult", "run"]

REPORT_JSON, REPORT_PNG = "reports/tiers.json", "reports/tiers.png"
FIRST = {"index": "latest trials", "quality": "highest scores"}  # what tier 1 holds


@dataclass(frozen=True)
class TiersResult:
    table: list[dict[str, Any]]
    text: str
    report: Path
    figure: Path
    splits: Path | None = None  # splits.json, None with fewer than two participants


def _section(
    config: TiersConfig, trials: list[int], tiers: list[int], table: list[dict[str, Any]], scores: list[Any]
) -> dict[str, Any]:
    ranges = {str(k): v for k, v in tier_ranges(trials, tiers).items()}
    if config.tier_by == "quality":
        return {
            "method": "score",
            "description": (
                f"tiers by the episode's score ({config.count} equal-count bins over the ranked scores); "
                "tier 1 = the highest scores (the best episodes), trained on first"
            ),
            "count": config.n_tiers,
            "edges": [],
            "ranges": ranges,
            "score_ranges": _score_ranges(tiers, scores),
            "unscored": sum(s is None for s in scores),
            "summary": table,
        }
    how = f"edges {list(config.edges)}" if config.edges else f"{config.count} equal-width bins over trials"
    return {
        "method": "trial_index",
        "description": f"tiers by trial number ({how}); tier 1 = the latest trials, trained on first",
        "count": config.n_tiers,
        "edges": list(config.edges),
        "ranges": ranges,
        "summary": table,
    }


def _score_ranges(tiers: list[int], scores: list[Any]) -> dict[str, list[float] | None]:
    out: dict[str, list[float] | None] = {}
    for tier in sorted(set(tiers)):
        got = [float(s) for s, t in zip(scores, tiers, strict=True) if t == tier and s is not None]
        out[str(tier)] = [round(min(got), 4), round(max(got), 4)] if got else None
    return out


def run(config: TiersConfig) -> TiersResult:
    """Tier every episode of ``config.dataset``; rewrite ``manifest.json`` and the tier reports."""
    ds = config.dataset
    with output_lock(ds):
        manifest = read_manifest(ds)
        episodes = manifest["episodes"]
        trials = [int(e["trial"]) for e in episodes]
        if config.tier_by == "index":
            assign_tiers(trials, config)  # refuses a bad manifest before anything is read
        with tqdm(total=len(episodes), desc="tiers: read", unit="ep", disable=not config.progress) as bar:
            info = map_ordered(
                load_episode_summary,
                [ds / e["path"] for e in episodes],
                ExecutorSpec("local", workers=config.workers),
                progress=bar.update,
                describe=lambda p: Path(p).name,
            )
        scores = [i["score"] for i in info]
        if config.tier_by == "quality":
            tiers = assign_quality_tiers(scores, config)
        else:
            tiers = assign_tiers(trials, config)
        table = tier_table(tiers, trials, info)
        section = _section(config, trials, tiers, table, scores)
        atomic_write_json(ds / REPORT_JSON, {"tiers": section})
        atomic_write_bytes(ds / REPORT_PNG, paths_png(tiers, info, FIRST[config.tier_by]))
        written = [REPORT_JSON, REPORT_PNG]
        splits = splits_record(episodes, config.folds, layouts=[i["layout"] for i in info])
        if splits is None:
            (ds / SPLITS_FILE).unlink(missing_ok=True)
        else:
            atomic_write_json(ds / SPLITS_FILE, splits)
            written.append(SPLITS_FILE)
        ours = (REPORT_JSON, REPORT_PNG, SPLITS_FILE)
        reports = [r for r in manifest.get("reports", []) if r["path"] not in ours]
        reports += [{"path": p, "sha256": sha256_file(ds / p)} for p in written]
        manifest = {
            **manifest,
            "episodes": [{**e, "tier": t} for e, t in zip(episodes, tiers, strict=True)],
            "tiers": section,
            "reports": sorted(reports, key=lambda r: r["path"]),
        }
        write_manifest(ds, manifest)
    splits_path = None if splits is None else ds / SPLITS_FILE
    return TiersResult(table, format_table(table), ds / REPORT_JSON, ds / REPORT_PNG, splits_path)
