"""A tiny end-to-end run: tiers -> train -> export through the CLI, with every promised output."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.cli import main
from schemas import validate
from stages.common.nav.mdp import Grid
from stages.common.nav.policy import Policy
from stages.train import TrainConfig, run, train_on_demos
from stages.train.errors import DemoError
from stages.train.synthetic import synthetic_demos
from tests.stages.handoff.tiny_dataset import make_dataset


@pytest.mark.slow
def test_cli_tiers_train_export(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset")
    run_dir, policy_dir = tmp_path / "run", tmp_path / "policy"
    with pytest.raises(DemoError, match="run `miracle tiers"):
        run(TrainConfig(ds, run_dir, progress=False, workers=1))
    assert main(["tiers", str(ds), "--count", "2", "--workers", "1", "--no-progress"]) == 0
    args = [
        "train",
        str(ds),
        "--out",
        str(run_dir),
        "--epochs",
        "2",
        "--ablation-epochs",
        "1",
        "--heldout",
        "1",
    ]
    assert main([*args, "--workers", "1", "--horizon", "24", "--no-progress"]) == 0
    metrics = json.loads((run_dir / "metrics.json").read_text())
    validate("miracle.metrics", metrics, "metrics.json")
    assert [r["order"] for r in metrics["curriculum"]] == ["best-first", "worst-first", "none"]
    assert all("heldout_nll_per_move" in st for r in metrics["curriculum"] for st in r["stages"])
    assert (
        metrics["dataset"]["manifest_sha256"]
        == json.loads((run_dir / "run.json").read_text())["training"]["dataset_manifest_sha256"]
    )
    for name in ("report.html", "figures/loss_per_stage.png", "figures/reward_maps.png", "figures/paths.png"):
        assert (run_dir / name).stat().st_size > 0
    assert main(["export", str(run_dir), "--out", str(policy_dir)]) == 0
    policy = Policy.load(policy_dir)
    assert policy.meta["training"]["dataset_manifest_sha256"] == metrics["dataset"]["manifest_sha256"]
    assert len(policy.plan((10.0, 10.0), np.array([0.0, -4.0]), np.array([2.0, 3.0]))) >= 1


def test_train_on_demos_meets_the_basics(tmp_path: Path) -> None:
    grid = Grid((10.0, 10.0), 0.5)
    demos = synthetic_demos(np.random.default_rng(2), 30, grid, n_participants=5)
    config = TrainConfig(
        tmp_path / "ds",
        tmp_path / "run",
        curriculum="none",
        epochs=10,
        ablation=False,
        heldout_participants=1,
        horizon=40,
        batch_size=4,
        lr=3e-3,
        hidden=(64, 64),
        bc_epochs=20,
        progress=False,
        workers=1,
        samples_per_episode=2,
    )
    result = train_on_demos(config, demos, grid, None)
    h = result.metrics["heldout"]
    assert h["nll_per_move"]["irl"] < 0.8 * h["nll_per_move"]["uniform"]
    assert h["nll_per_step"]["irl"] < h["nll_per_step"]["uniform"]
    assert h["evd"]["irl"] is not None and h["success_rate"]["humans"] is not None
    assert len(result.metrics["curriculum"]) == 1
    assert (tmp_path / "run" / "model.npz").is_file()
