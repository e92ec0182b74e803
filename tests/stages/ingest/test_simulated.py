"""Ingest of the simulator's output (both DeFINE builds): goals resolved agree with the ground truth."""

from __future__ import annotations

from pathlib import Path

from stages.common.io.episode_io import read_episode, read_manifest
from stages.ingest import IngestConfig, run
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate
from stages.verify import verify_dataset


def test_simulated_mixed_study_round_trip(tmp_path: Path) -> None:
    raw, truth = tmp_path / "raw", tmp_path / "truth.json"
    simulate(
        SimulateConfig(
            out=raw,
            truth_out=truth,
            participants=3,
            seed=3,
            build="mixed",
            n_training=3,
            n_testing=3,
            progress=False,
        )
    )
    (tmp_path / "key").write_text("a" * 64)
    result = run(
        IngestConfig(raw=raw, out=tmp_path / "ds", key=tmp_path / "key", truth=truth, progress=False)
    )
    manifest = read_manifest(tmp_path / "ds")
    assert result.episodes == 18 and manifest["rejected"] == [] and manifest["ground_truth"] is True
    metas = [read_episode(tmp_path / "ds" / e["path"]).meta for e in manifest["episodes"]]
    assert {m["source_format"] for m in metas} == {"define-4col", "define-6col"}
    assert {m["scoring_method"] is None for m in metas} == {True, False}
    resolved = [m for m in metas if m["active_goal"] is not None]
    assert len(resolved) >= 15
    assert all(m["active_goal"] == m["true_goal"] for m in resolved)
    assert verify_dataset(tmp_path / "ds").findings == ()
