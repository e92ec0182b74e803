"""scripts/irl_bc_decisions.py on a tiny trained run: the fold plan, BC and IRL as training made them."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType

import numpy as np

from pipeline.cli import main as cli
from tests.stages.handoff.tiny_dataset import make_dataset

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "irl_bc_decisions.py"


def _script() -> ModuleType:  # scripts/ is no package: the module from its file
    spec = importlib.util.spec_from_file_location("irl_bc_decisions", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_decisions_reproduce_the_runs_figures(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset", flies=True)
    assert cli(["tiers", str(ds), "--count", "2", "--workers", "1", "--no-progress"]) == 0
    run = tmp_path / "run"
    args = ["train", str(ds), "--out", str(run), "--epochs", "2", "--bc-epochs", "3", "--folds", "2"]
    assert cli([*args, "--workers", "1", "--horizon", "24", "--no-progress"]) == 0
    script, out = _script(), tmp_path / "diag"
    assert script.main([str(run), str(ds), "--out", str(out)]) == 0
    metrics = json.loads((run / "metrics.json").read_text())
    table = json.loads((out / "table.json").read_text())
    assert table["bc_best_epoch"] == {str(f["fold"]): [f["bc_best_epoch"]] * 2 for f in metrics["folds"]}
    every = table["cells"][0]
    cv = metrics["cv"]["models"]
    # the same decisions scored by the same IRL checkpoints and the same (retrained) BC as training's
    assert every["irl"] == cv["irl"]["nll_per_move"]["mean"]
    assert every["bc"] == cv["bc"]["nll_per_move"]["mean"]
    assert every["n"] == sum(c["n"] for c in table["cells"] if c["group"] == "kind")
    assert np.isclose(
        sum(c["share"] for c in table["cells"] if c["group"] == "kind"), every["diff"], atol=1e-5
    )
    assert {"n", "irl", "bc", "diff", "ci95", "share"} <= set(every)
    first = {p.name: p.stat().st_mtime_ns for p in out.glob("*.npz")}
    assert sorted(first) == ["bc_fold-0.npz", "bc_fold-1.npz", "decisions_fold-0.npz", "decisions_fold-1.npz"]
    assert script.main([str(run), str(ds), "--out", str(out), "--folds", "1"]) == 0  # the cache, reused
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("*.npz")} == first
    assert json.loads((out / "table.json").read_text())["folds"] == [1]
    assert script.main([str(run), str(tmp_path / "nowhere"), "--out", str(out)]) == 2
