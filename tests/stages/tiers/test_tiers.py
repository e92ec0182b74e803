"""Tiers by trial index: tier 1 = latest trials, written into a schema-valid manifest with reports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.tiers import TiersConfig, run
from stages.tiers.assign import assign_tiers, tier_ranges
from stages.tiers.errors import TiersConfigError
from tests.stages.handoff.tiny_dataset import make_dataset


def test_equal_bins_and_edges() -> None:
    trials = list(range(1, 31))
    tiers = assign_tiers(trials, TiersConfig(Path("d")))
    assert tiers[:10] == [3] * 10 and tiers[10:20] == [2] * 10 and tiers[20:] == [1] * 10
    assert tier_ranges(trials, TiersConfig(Path("d"))) == {1: [21, 30], 2: [11, 20], 3: [1, 10]}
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
