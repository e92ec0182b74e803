"""reader/README.md's example runs as written against a bundle named ``BUNDLE``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from stages.handoff import HandoffConfig, run
from tests.stages.handoff.tiny_dataset import ROWS, make_dataset

README = Path(__file__).resolve().parents[2] / "reader" / "README.md"


def test_reader_readme_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("torch")
    (block,) = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)
    dataset = make_dataset(tmp_path / "dataset", {"training": 1, "test": 2})
    run(HandoffConfig(dataset, tmp_path / "BUNDLE", progress=False))
    monkeypatch.chdir(tmp_path)
    scope: dict[str, object] = {"__name__": "__readme__"}
    exec(compile(block, f"{README}:python", "exec"), scope)
    assert len(scope["test"]) == 2 and len(scope["every"]) == 4 * ROWS  # type: ignore[arg-type]
    assert "raw_pos_x" in scope["df"].columns  # type: ignore[attr-defined]
