"""``miracle ingest`` on the command line: help, exit codes, one-line errors, the key never printed."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from pipeline.cli import main
from tests.stages.ingest.define_files import SessionSpec, write_session


def test_help_explains_the_options(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["ingest", "--help"])
    assert done.value.code == 0
    text = capsys.readouterr().out
    for word in ("--key", "--new-key", "--truth", "--executor", "--workers", "byte-identical", "pseudonyms"):
        assert word in text


def test_ingest_exit_codes_and_messages(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    raw, key, out = tmp_path / "raw", tmp_path / "keys" / "k", tmp_path / "ds"
    write_session(SessionSpec(raw, trials=((1, 0), (2, 1))))
    assert main(["ingest", str(raw), "--out", str(out), "--key", str(key), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such key file" in err and "--new-key" in err
    assert main(["ingest", str(raw), "--out", str(out), "--key", str(key), "--new-key", "--no-progress"]) == 0
    captured = capsys.readouterr()
    assert "ingest: 2 episodes from 1 sessions" in captured.out
    secret = key.read_text().strip()
    assert secret not in captured.out + captured.err
    assert main(["ingest", str(tmp_path / "missing"), "--out", str(out), "--key", str(key)]) == 2
    assert "not a folder" in capsys.readouterr().err


@pytest.mark.skipif(importlib.util.find_spec("ray") is not None, reason="the ray extra is installed")
def test_ray_without_the_extra_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    raw = tmp_path / "raw"
    write_session(SessionSpec(raw, trials=((1, 0), (2, 1))))
    args = ["ingest", str(raw), "--out", str(tmp_path / "ds"), "--key", str(tmp_path / "k"), "--new-key"]
    assert main([*args, "--executor", "ray", "--no-progress"]) == 2
    assert "ray extra" in capsys.readouterr().err
