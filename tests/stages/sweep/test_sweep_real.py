"""A real (tiny) sweep through ``miracle sweep``: the training and tiers stages wired in; Ray equals local."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline import cli
from stages.common.io.episode_io import read_manifest
from stages.sweep.datasets import link_dataset
from tests.stages.common.runner.ray_fixtures import ray_instance, tiny_dataset, tiny_raw

__all__ = ["ray_instance", "tiny_dataset", "tiny_raw"]  # fixtures, imported for pytest

GRID = "tiers=2;seeds=0,1;folds=2;epochs=2;bc_epochs=2;samples_per_episode=1;figure_episodes=1"
RUNS = ("tiers-2_sightings_causal_best-first_seed-0", "tiers-2_sightings_causal_best-first_seed-1")


def _sweep(dataset: Path, out: Path, *options: str) -> dict[str, bytes]:
    assert (
        cli.main(["sweep", str(dataset), "--out", str(out), "--grid", GRID, "--no-progress", *options]) == 0
    )
    files = {
        name: (out / name).read_bytes() for name in ("table.csv", "table.md", "comparison.png", "index.html")
    }
    for run in RUNS:
        for name in ("metrics.json", "run.json", "model.npz"):
            files[f"{run}/{name}"] = (out / "runs" / run / name).read_bytes()
    return files


def test_copy_follows_the_dataset(tiny_dataset: Path, tmp_path: Path) -> None:
    copy = link_dataset(tiny_dataset, tmp_path / "copy")
    (copy / "episodes" / "stale.mcap").write_bytes(b"old")
    (copy / "manifest.json").write_text("{}")
    link_dataset(tiny_dataset, copy)
    assert (copy / "manifest.json").read_bytes() == (tiny_dataset / "manifest.json").read_bytes()
    assert not (copy / "episodes" / "stale.mcap").exists()
    episodes = [e["path"] for e in read_manifest(copy)["episodes"]]
    assert all((copy / p).stat().st_ino == (tiny_dataset / p).stat().st_ino for p in episodes)


@pytest.mark.ray
@pytest.mark.slow
def test_sweep_on_ray_equals_local(ray_instance: object, tiny_dataset: Path, tmp_path: Path) -> None:
    before = (tiny_dataset / "manifest.json").read_bytes()
    local = _sweep(tiny_dataset, tmp_path / "local", "--executor", "local", "--workers", "2")
    on_ray = _sweep(tiny_dataset, tmp_path / "ray", "--executor", "ray", "--workers", "2")
    assert on_ray == local
    assert local[f"{RUNS[0]}/metrics.json"] != local[f"{RUNS[1]}/metrics.json"]  # seeds really differ
    tiered = read_manifest(tmp_path / "ray" / "datasets" / "tiers-2")
    assert {e["tier"] for e in tiered["episodes"]} == {1, 2}
    assert (tiny_dataset / "manifest.json").read_bytes() == before  # DATASET is never written
