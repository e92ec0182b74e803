"""``miracle score RUN DATASET --out FILE``: a run's IRL, BC and fitted rules scored on another dataset."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.cli import main
from schemas import validate
from tests.stages.handoff.tiny_dataset import make_dataset


@pytest.mark.slow
def test_a_run_scores_another_dataset_with_its_own_models(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset", flies=True)
    other = make_dataset(tmp_path / "other", flies=True)
    run = tmp_path / "run"
    for d in (ds, other):
        assert main(["tiers", str(d), "--count", "2", "--workers", "1", "--no-progress"]) == 0
    args = ["train", str(ds), "--out", str(run), "--epochs", "1", "--bc-epochs", "1", "--folds", "2"]
    assert main([*args, "--workers", "1", "--horizon", "24", "--no-progress"]) == 0
    rules = json.loads((run / "rules.json").read_text())["rules"]
    assert "circle_fit" in rules and set(rules["circle_fit"]) == {"slope", "bias", "type_cost"}
    out = tmp_path / "score.json"
    assert main(["score", str(run), str(other), "--out", str(out), "--no-progress"]) == 0
    record = json.loads(out.read_text())
    validate("miracle.score", record, "score.json")
    n = len(json.loads((other / "manifest.json").read_text())["episodes"])
    assert record["episodes"] == n == len(record["per_episode"]) and record["participants"] == 2
    models = record["models"]
    assert {"irl", "bc", "rule_circle_fit", "uniform", "humans"} <= set(models)
    assert (run / "bc.npz").is_file()
    assert np.isfinite(models["bc"]["nll_per_move"]["mean"])
    assert models["uniform"]["nll_per_move"]["mean"] == pytest.approx(np.log(9), abs=1e-6)
    scored = [r for r in record["per_episode"] if "nll" in r["models"]["irl"]]
    moves = sum(r["n_actions"] for r in scored)
    assert models["irl"]["nll_per_move"]["mean"] == pytest.approx(
        sum(r["models"]["irl"]["nll"] for r in scored) / moves, abs=1e-5
    )
    again = tmp_path / "again.json"
    assert main(["score", str(run), str(other), "--out", str(again), "--no-progress"]) == 0
    assert again.read_bytes() == out.read_bytes()  # nothing is fitted on the dataset: the same bytes
