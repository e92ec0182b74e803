"""`miracle export` writes a schema-valid, deterministic artifact that loads; broken runs are refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pipeline.cli import main
from schemas import validate
from stages.common.nav.policy import POLICY_FILE, WEIGHTS_FILE, Policy
from stages.export import ExportConfig, run
from stages.export.errors import RunError
from tests.stages.common.nav.policy_fixtures import make_run


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_run(tmp_path_factory.mktemp("run"), epochs=3, n_episodes=16)


def test_cli_export_is_valid_and_deterministic(run_dir: Path, tmp_path: Path) -> None:
    assert main(["export", str(run_dir), "--out", str(tmp_path / "a")]) == 0
    assert main(["export", str(run_dir), "--out", str(tmp_path / "b")]) == 0
    for name in (POLICY_FILE, WEIGHTS_FILE):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    spec = json.loads((tmp_path / "a" / POLICY_FILE).read_text())
    validate("miracle.policy", spec, "policy.json")
    assert spec["features"]["kind"] == "sightings" and spec["features"]["stimulus"] == "causal"
    assert spec["features"]["seconds_per_step"] > 0.1 and len(spec["actions"]) == 9
    assert "nll_per_move" in spec["metrics"]["heldout"]
    assert (tmp_path / "a" / "run_record.json").is_file()
    Policy.load(tmp_path / "a")


def test_tampered_run_weights_refused(run_dir: Path, tmp_path: Path) -> None:
    broken = tmp_path / "run"
    broken.mkdir()
    for f in run_dir.iterdir():
        (broken / f.name).write_bytes(f.read_bytes())
    (broken / "model.npz").write_bytes(b"not weights")
    with pytest.raises(RunError, match=r"not the weights run\.json records"):
        run(ExportConfig(run=broken, out=tmp_path / "p"))
    (broken / "metrics.json").unlink()
    with pytest.raises(RunError, match="missing run description"):
        run(ExportConfig(run=tmp_path / "nothing", out=tmp_path / "p"))
