"""End-to-end runs: tiers -> train -> export through the CLI, and cross-validation on synthetic walkers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.cli import main
from schemas import validate
from stages.common.nav.mdp import Grid
from stages.common.nav.observation import SightingStream
from stages.common.nav.policy import Policy
from stages.train import TrainConfig, run, train_on_demos
from stages.train.errors import DemoError
from stages.train.loading import Excluded
from stages.train.synthetic import synthetic_demos
from tests.stages.handoff.tiny_dataset import make_dataset


@pytest.mark.slow
def test_cli_tiers_train_export(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset", flies=True)  # the sightings default observes the flies shown
    run_dir, policy_dir = tmp_path / "run", tmp_path / "policy"
    with pytest.raises(DemoError, match="run `miracle tiers"):
        run(TrainConfig(ds, run_dir, progress=False, workers=1))
    assert main(["tiers", str(ds), "--count", "2", "--workers", "1", "--no-progress"]) == 0
    args = ["train", str(ds), "--out", str(run_dir), "--epochs", "2", "--bc-epochs", "2", "--folds", "2"]
    assert main([*args, "--workers", "1", "--horizon", "24", "--no-progress"]) == 0
    metrics = json.loads((run_dir / "metrics.json").read_text())
    validate("miracle.metrics", metrics, "metrics.json")
    assert metrics["cv"]["folds"] == 2 and metrics["cv"]["stimulus"] == "causal"
    assert metrics["settings"]["features"] == "sightings"  # the default
    assert not any(f["epochs_chosen_on_validation"] for f in metrics["folds"])  # two folds: no room for it
    assert (
        metrics["dataset"]["manifest_sha256"]
        == json.loads((run_dir / "run.json").read_text())["training"]["dataset_manifest_sha256"]
    )
    for name in (
        "report.html",
        "figures/loss_per_stage.png",
        "figures/reward_moments.png",
        "figures/rollouts.png",
    ):
        assert (run_dir / name).stat().st_size > 0
    assert main(["export", str(run_dir), "--out", str(policy_dir)]) == 0
    policy = Policy.load(policy_dir)
    assert policy.meta["training"]["dataset_manifest_sha256"] == metrics["dataset"]["manifest_sha256"]
    # whom the exported model never trained on: the final split's epoch choosers (fold 0 of 2: one person)
    held = policy.meta["training"]["held_out_participants"]
    assert len(held) == 1 and policy.meta["training"]["train_participants"] == 1
    seen = SightingStream()
    for t in np.arange(0.0, 2.0, 0.1):
        seen.add(float(t), np.array([2.0 + np.cos(t), 3.0 + np.sin(t)]))
    decision = policy.decide((10.0, 10.0), np.array([0.0, -4.0]), seen.sightings(), now=2.0)
    assert len(decision.waypoints) >= 1 and 0.0 <= decision.p_exit <= 1.0


def test_cross_validation_holds_out_everyone_once_and_counts_the_left_out(tmp_path: Path) -> None:
    grid = Grid((10.0, 10.0), 0.5)
    demos = synthetic_demos(np.random.default_rng(2), 40, grid, n_participants=5)
    config = TrainConfig(
        tmp_path / "ds",
        tmp_path / "run",
        curriculum="none",
        features="circle",  # the sightings reward learns more slowly (test_decide.py trains it longer)
        epochs=8,
        folds=5,
        horizon=40,
        batch_size=4,
        hidden=(32, 32),
        bc_epochs=10,
        progress=False,
        workers=1,
        samples_per_episode=2,
    )
    excluded = [Excluded("p-x_S001_T001", "no stimulus samples (no cue to observe)")]
    result = train_on_demos(config, demos, grid, None, excluded)
    m = result.metrics
    validate("miracle.metrics", m, "metrics.json")
    cv = m["cv"]
    assert cv["episodes"] == len(demos) and cv["participants"] == 5
    assert sum(f["test_participants"] for f in m["folds"]) == 5
    assert all(f["epochs_chosen_on_validation"] for f in m["folds"])
    assert m["dataset"]["excluded"]["count"] == 1 and m["dataset"]["episodes"] == len(demos) + 1
    irl, uniform = cv["models"]["irl"], cv["models"]["uniform"]
    assert irl["nll_per_move"]["mean"] < 0.8 * uniform["nll_per_move"]["mean"]
    lo, hi = irl["success"]["ci95"]
    assert lo <= irl["success"]["mean"] <= hi
    assert cv["models"]["rule_oracle_goal"]["success"]["mean"] >= 0.9  # the true goal, fitted scalars
    assert cv["best_rule"] in {"circle_fit", "running_mean", "latest", "near", "first"}  # never the oracle
    rules = cv["rules_train_nll_per_move"]
    usable = [v for k, v in rules.items() if k != "oracle_goal"]
    assert rules[cv["best_rule"]] == min(usable)  # named by the training folds' NLL
    assert {"irl-bc", "irl-rule_circle_fit", "irl-best_rule"} <= set(cv["paired"])
    assert (tmp_path / "run" / "model.npz").is_file()
    assert (
        "excluded" in (tmp_path / "run" / "report.html").read_text().lower()
        or "left out" in (tmp_path / "run" / "report.html").read_text()
    )
