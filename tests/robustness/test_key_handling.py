"""The pseudonym key: never inside a dataset or a bundle, owner-only, never printed or logged, never made
silently. A missing key is an error unless ``--new-key`` asks for one."""

from __future__ import annotations

import base64
import logging
import os
from collections.abc import Callable
from pathlib import Path

import pytest

from pipeline.cli import main
from stages.handoff import HandoffConfig
from stages.handoff import run as handoff
from tests.robustness.leaks import find_markers
from tests.robustness.study import ingest


def _cli(
    argv: list[str], capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture
) -> tuple[int, str]:
    caplog.set_level(logging.DEBUG)
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out + captured.err + caplog.text


def _ingest_argv(raw: Path, out: Path, key: Path, *extra: str) -> list[str]:
    return ["ingest", str(raw), "--out", str(out), "--key", str(key), "--no-progress", "--executor", "serial",
            *extra]  # fmt: skip


def _one_error_line(code: int, output: str, *words: str) -> None:
    lines = [line for line in output.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("miracle ingest: error: --key "), output
    assert all(w in lines[0] for w in words), lines[0]


@pytest.fixture
def dataset(sim_study: tuple[Path, Path], tmp_path: Path) -> tuple[Path, Path]:
    raw, _ = sim_study
    ingest(raw, tmp_path / "dataset", tmp_path / "secrets" / "key")
    return raw, tmp_path / "dataset"


@pytest.mark.parametrize("where", ["out", "out/sub", "dataset", "bundle", "bundle/episodes", "symlink"])
def test_key_inside_a_dataset_or_bundle_is_refused(
    where: str,
    dataset: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
    note: Callable[..., None],
) -> None:
    """Inside this run's output, inside another dataset, inside a bundle, or reached through a symlink."""
    raw, existing = dataset
    out = tmp_path / "out"
    if where.startswith("bundle"):
        handoff(HandoffConfig(existing, tmp_path / "bundle", progress=False))
    targets = {"dataset": existing / "pseudonym.key", "symlink": tmp_path / "link" / "pseudonym.key"}
    if where == "symlink":
        (tmp_path / "link").symlink_to(out, target_is_directory=True)
    key = targets.get(where, tmp_path / where / "pseudonym.key")
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    code, output = _cli(_ingest_argv(raw, out, key, "--new-key"), capsys, caplog)
    _one_error_line(code, output, "inside")
    note(key_refusals=1)
    assert not key.exists()
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before


def test_missing_key_is_an_error_unless_new_key(
    sim_study: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
) -> None:
    raw, _ = sim_study
    key, out = tmp_path / "secrets" / "pseudonym.key", tmp_path / "out"
    code, output = _cli(_ingest_argv(raw, out, key), capsys, caplog)
    _one_error_line(code, output, "no such key file", "--new-key")
    assert not key.exists() and not out.exists()
    old = os.umask(0)  # a permissive umask must not loosen the key's mode
    try:
        code, output = _cli(_ingest_argv(raw, out, key, "--new-key"), capsys, caplog)
    finally:
        os.umask(old)
    assert code == 0, output
    assert key.stat().st_mode & 0o777 == 0o600
    assert len(key.read_bytes().strip()) == 64
    assert [p.name for p in key.parent.iterdir()] == ["pseudonym.key"]  # no temporary left beside it


def _forms(secret: bytes) -> list[str]:
    """The key as text, its hex and base64 forms (how a careless log line would show it)."""
    return [secret.decode(), secret.hex(), base64.b64encode(secret).decode()]


def test_key_is_never_printed_logged_or_written(
    sim_study: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
    note: Callable[..., None],
) -> None:
    raw, _ = sim_study
    key, out = tmp_path / "secrets" / "pseudonym.key", tmp_path / "out"
    outputs = []
    outputs.append(_cli(_ingest_argv(raw, out, key, "--new-key"), capsys, caplog)[1])
    outputs.append(_cli(_ingest_argv(raw, out, key), capsys, caplog)[1])  # a rerun with the same key
    outputs.append(_cli(_ingest_argv(tmp_path / "nowhere", out, key), capsys, caplog)[1])  # an error
    short = tmp_path / "short.key"
    short.write_bytes(b"tooshort-but-secret-9f8e7d")
    outputs.append(_cli(_ingest_argv(raw, tmp_path / "o2", short), capsys, caplog)[1])
    secret = key.read_bytes().strip()
    forms = [*_forms(secret), *_forms(short.read_bytes())]
    text = "\n".join(outputs)
    assert [f for f in forms if f in text] == []
    findings, searched = find_markers([out], forms)
    note(key_forms_searched=searched)
    assert findings == []
    assert "tooshort" not in text


def test_key_file_that_is_not_a_file_is_a_clear_error(
    sim_study: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
) -> None:
    raw, _ = sim_study
    (tmp_path / "keydir").mkdir()
    code, output = _cli(_ingest_argv(raw, tmp_path / "out", tmp_path / "keydir"), capsys, caplog)
    _one_error_line(code, output)
