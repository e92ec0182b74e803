"""``miracle results``: the README's tables are derived from the given JSON, idempotently, and drift fails."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pipeline.cli import main
from pipeline.results import BEGIN, END, render, replace_block
from schemas.errors import ConfigError


def _fig(mean: float, lo: float, hi: float) -> dict:
    return {"mean": mean, "ci95": [lo, hi]}


METRICS = {
    "settings": {"features": "sightings"},
    "cv": {
        "folds": 5,
        "participants": 15,
        "episodes": 450,
        "repeats": {"count": 3},
        "models": {
            "irl": {"success": _fig(0.8123, 0.7, 0.9), "nll_per_move": _fig(1.31449, 1.2, 1.4)},
            "bc": {"success": _fig(0.5, 0.3, 0.7)},
        },
        "paired": {"irl-bc": {"nll_per_move": _fig(-0.0123, -0.05, 0.02)}},
    },
}


def _out(tmp_path: Path, metrics: dict) -> Path:
    out = tmp_path / "out"
    (out / "run").mkdir(parents=True)
    (out / "run" / "metrics.json").write_text(json.dumps(metrics))
    return out


def test_the_tables_are_the_json_rounded() -> None:
    block = render({"train": METRICS})
    assert "| irl | 0.81 [0.70, 0.90] | - | - | 1.314 [1.200, 1.400] |" in block
    assert "| irl-bc | - | - | - | -0.012 [-0.050, +0.020] |" in block
    assert "5 folds x 3 repeat(s) over 15 participants, 450 held-out episodes" in block
    assert "Not run: `out/dataset/manifest.json`" in block  # what is missing is said, not invented


def test_update_is_idempotent_and_check_fails_on_drift(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\nprose kept\n{BEGIN}\nold hand-written 0.86\n{END}\n\nafter\n")
    out = _out(tmp_path, METRICS)
    args = ["results", "--readme", str(readme), "--out", str(out)]
    assert main([*args, "--check"]) == 1  # the hand-written figure is not what the JSON says
    assert main(args) == 0
    first = readme.read_bytes()
    assert b"0.86" not in first and b"prose kept\n" in first and first.endswith(b"\n\nafter\n")
    assert main(args) == 0 and readme.read_bytes() == first
    assert main([*args, "--check"]) == 0
    changed = json.loads(json.dumps(METRICS))
    changed["cv"]["models"]["irl"]["success"]["mean"] = 0.7
    (out / "run" / "metrics.json").write_text(json.dumps(changed))
    assert main([*args, "--check"]) == 1
    assert "differs" in capsys.readouterr().out and readme.read_bytes() == first


def test_a_readme_without_the_markers_is_refused() -> None:
    with pytest.raises(ConfigError, match="needs one `<!-- results:begin -->` line"):
        replace_block("# no markers\n", "x")
    with pytest.raises(ConfigError):
        replace_block(f"{END}\n{BEGIN}\n", "x")


def test_the_bench_table_says_whether_each_target_is_met() -> None:
    row = {
        "bench": "go1",
        "metric": "real-time factor",
        "unit": "x",
        "ours": 47.8,
        "peer": 80.0,
        "peer_name": "bare mj_step",
        "ratio": 0.5975,
        "target": 0.6,
        "meets_target": False,
        "note": "24 rooms | 2 workers",
    }
    block = render({"bench": [row, row | {"bench": "ingest", "target": None, "meets_target": None}]})
    head = "| go1 | real-time factor [x] | 47.8 | 80 (bare mj_step) | 0.60x"
    assert f"{head} | >= 0.6 | **no** | 24 rooms / 2 workers |" in block
    assert "| ingest | real-time factor [x] | 47.8 | 80 (bare mj_step) | 0.60x | - | - |" in block
