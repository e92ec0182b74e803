"""Run records: the config, the versions and the stage are written beside the outputs; timing apart."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from pipeline.runrecord import record_run


@dataclass(frozen=True)
class _Config:
    out: Path
    epochs: int = 30
    orders: tuple[str, ...] = field(default_factory=lambda: ("best-first", "none"))


def test_record_holds_config_versions_and_extras(tmp_path: Path) -> None:
    config = _Config(out=tmp_path)
    with record_run("train", config, tmp_path) as extra:
        extra["inputs"] = {"manifest_sha256": "ab" * 32}
    record = json.loads((tmp_path / "run_record.json").read_text())
    assert record["stage"] == "train"
    assert record["config"] == {"out": str(tmp_path), "epochs": 30, "orders": ["best-first", "none"]}
    assert record["inputs"] == {"manifest_sha256": "ab" * 32}
    assert {"python", "miracle", "numpy", "torch", "mcap"} <= set(record["versions"])
    assert "command" not in record  # raw paths on a command line can carry participant ids
    assert json.loads((tmp_path / "run_timing.json").read_text())["seconds"] >= 0


def test_rerun_gives_the_same_record_bytes(tmp_path: Path) -> None:
    for out in (tmp_path / "a", tmp_path / "b"):
        with record_run("export", _Config(out=tmp_path), out):
            pass
    assert (tmp_path / "a" / "run_record.json").read_bytes() == (
        tmp_path / "b" / "run_record.json"
    ).read_bytes()


def test_failed_block_writes_no_record(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), record_run("train", _Config(out=tmp_path), tmp_path):
        raise RuntimeError("stage failed")
    assert not (tmp_path / "run_record.json").exists()
