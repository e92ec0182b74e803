"""Tiers by trial index: tier 1 = latest trials, written into a schema-valid manifest with reports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.tiers import TiersConfig, run
from stages.tiers.assign import assign_quality_tiers, assign_tiers, tier_ranges
from stages.tiers.errors import TiersConfigError
from tests.stages.handoff.tiny_dataset import make_dataset


def test_equal_bins_and_edges() -> None:
    trials = list(range(1, 31))
    tiers = assign_tiers(trials, TiersConfig(Path("d")))
    assert tiers[:10] == [3] * 10 and tiers[10:20] == [2] * 10 and tiers[20:] == [1] * 10
    assert tier_ranges(trials, tiers) == {1: [21, 30], 2: [11, 20], 3: [1, 10]}
    by_edges = assign_tiers([1, 5, 6, 15, 16], TiersConfig(Path("d"), edges=(5, 15)))
    assert by_edges == [3, 3, 2, 2, 1]
    assert assign_tiers([1, 2, 3], TiersConfig(Path("d"), count=1)) == [1, 1, 1]
    with pytest.raises(TiersConfigError, match="ascending"):
        TiersConfig(Path("d"), edges=(10, 5))


def test_run_writes_manifest_and_reports(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset")
    result = run(TiersConfig(ds, count=2, workers=1, progress=False))
    manifest = read_manifest(ds)  # validates against miracle.manifest
    assert {e["trial"]: e["tier"] for e in manifest["episodes"]} == {1: 2, 2: 1}
    section = manifest["tiers"]
    assert section["count"] == 2 and section["ranges"] == {"1": [2, 2], "2": [1, 1]}
    assert [r["tier"] for r in result.table] == [1, 2]
    assert result.table[0]["blocks"] == {"test": 2} and result.table[0]["episodes"] == 2
    reports = {r["path"]: r["sha256"] for r in manifest["reports"]}
    for rel in ("reports/tiers.json", "reports/tiers.png"):
        assert reports[rel] == sha256_file(ds / rel)
    assert (ds / "reports/tiers.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((ds / "reports/tiers.json").read_text())["tiers"]["summary"] == result.table
    assert "tier episodes" in result.text.splitlines()[0]
    # rerunning with other edges replaces the assignment, not duplicates the reports
    run(TiersConfig(ds, edges=(1,), workers=1, progress=False))
    again = read_manifest(ds)
    assert len([r for r in again["reports"] if r["path"] == "reports/tiers.png"]) == 1
    assert {e["trial"]: e["tier"] for e in again["episodes"]} == {1: 2, 2: 1}


def test_quality_tiers_put_the_best_scores_first() -> None:
    config = TiersConfig(Path("d"), tier_by="quality", count=3)
    scores = [10.0, 900.0, None, 500.0, 700.0, 20.0]
    tiers = assign_quality_tiers(scores, config)
    assert tiers == [3, 1, 3, 2, 1, 2]  # equal-count bins over the ranking; no score ranks last
    ranked = sorted(range(6), key=lambda i: tiers[i])
    known = [scores[i] for i in ranked if scores[i] is not None]
    assert known == sorted(known, reverse=True)
    with pytest.raises(TiersConfigError, match="--count"):
        TiersConfig(Path("d"), tier_by="quality", edges=(10,))


def test_run_by_quality_writes_the_score_ranges(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset")
    run(TiersConfig(ds, tier_by="quality", count=2, workers=1, progress=False))
    section = read_manifest(ds)["tiers"]
    assert section["method"] == "score" and section["unscored"] == 0
    assert section["score_ranges"]["1"][0] >= section["score_ranges"]["2"][1]  # tier 1: the better scores
    assert section["ranges"] and section["summary"][0]["mean_score"] >= section["summary"][1]["mean_score"]
