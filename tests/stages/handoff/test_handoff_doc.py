"""docs/HANDOFF.md's and README.md's Python examples run as written against a bundle at ``out/bundle``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from stages.handoff import HandoffConfig, run

DOC = Path(__file__).resolve().parents[3] / "docs" / "HANDOFF.md"
README = Path(__file__).resolve().parents[3] / "README.md"


def _python_blocks(doc: Path = DOC) -> list[str]:
    return re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.DOTALL)


def test_doc_has_the_loader_and_rosbags_examples() -> None:
    blocks = _python_blocks()
    assert len(blocks) == 2
    assert "open_dataset" in blocks[0] and "torch_steps" in blocks[0] and "AnyReader" in blocks[1]


@pytest.mark.parametrize("index", [0, 1])
def test_doc_example_runs(
    index: int,
    tiny_dataset: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    pytest.importorskip("torch")
    run(HandoffConfig(tiny_dataset, tmp_path / "out" / "bundle", formats=("rosbag2",), progress=False))
    monkeypatch.chdir(tmp_path)
    exec(compile(_python_blocks()[index], f"{DOC}:block{index}", "exec"), {"__name__": "__doc_example__"})
    printed = capsys.readouterr().out
    assert ("<MiracleDataset bundle out/bundle: 4 episodes>" in printed) if index == 0 else printed.strip()


def test_readme_example_runs(
    tiny_dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("torch")
    (block,) = _python_blocks(README)
    run(HandoffConfig(tiny_dataset, tmp_path / "out" / "bundle", progress=False))
    monkeypatch.chdir(tmp_path)
    exec(compile(block, f"{README}:block0", "exec"), {"__name__": "__doc_example__"})
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("(") and "p-" in lines[0]
    assert lines[-1].endswith(" steps") and int(lines[-1].split()[0]) > 0
