"""``miracle handoff`` and ``miracle verify BUNDLE`` from the command line."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pipeline.cli import main
from tests.stages.handoff.tiny_dataset import make_dataset


def test_handoff_then_verify_the_copy(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dataset = make_dataset(tmp_path / "dataset", {"training": 1, "test": 2})
    bundle = tmp_path / "bundle"
    code = main(
        [
            "handoff",
            str(dataset),
            "--out",
            str(bundle),
            "--format",
            "rosbag2",
            "--licence",
            "CC0-1.0",
            "--no-progress",
        ]
    )
    assert code == 0
    assert "4 episodes, 4 rosbag2 bags" in capsys.readouterr().out
    assert "`CC0-1.0`" in (bundle / "LICENSE.md").read_text()
    received = Path(shutil.copytree(bundle, tmp_path / "elsewhere" / "bundle"))
    shutil.rmtree(dataset)  # the receiving side has only the bundle
    assert main(["verify", str(received), "--no-progress"]) == 0
    assert "verify: ok: 4 episodes" in capsys.readouterr().out
    (received / "README.md").unlink()
    assert main(["verify", str(received), "--no-progress"]) == 1
    assert "README.md: missing (listed in manifest-sha256.txt)" in capsys.readouterr().out


def test_handoff_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handoff", str(tmp_path / "nothing"), "--out", str(tmp_path / "b"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("miracle handoff: error: ") and "manifest" in err and "\n" not in err
