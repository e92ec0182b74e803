"""Atomic writes leave either the old file or the complete new one, never a partial file."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas.errors import InputError
from stages.common.io.atomic import (
    TMP_PREFIX,
    atomic_open,
    atomic_write_json,
    canonical_json,
    remove_stale_temporaries,
)


def test_write_then_replace(tmp_path: Path) -> None:
    target = tmp_path / "a" / "b.json"
    atomic_write_json(target, {"b": 1, "a": [1.5]})
    assert target.read_text() == '{\n  "a": [\n    1.5\n  ],\n  "b": 1\n}\n'
    atomic_write_json(target, {"c": 2})
    assert target.read_text() == canonical_json({"c": 2})
    assert not list(tmp_path.rglob(f"{TMP_PREFIX}*"))


def test_error_inside_block_keeps_old_file(tmp_path: Path) -> None:
    target = tmp_path / "f.bin"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_open(target) as handle:
        handle.write(b"half")
        raise RuntimeError("crash")
    assert target.read_bytes() == b"old"
    assert not list(tmp_path.glob(f"{TMP_PREFIX}*"))


def test_canonical_json_refuses_nan() -> None:
    with pytest.raises(ValueError, match="not JSON compliant"):
        canonical_json({"x": float("nan")})


def test_unwritable_folder_is_a_clear_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(InputError, match="cannot write here"):
        atomic_write_json(blocker / "sub" / "f.json", {})


def test_stale_temporaries_are_swept(tmp_path: Path) -> None:
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / f"{TMP_PREFIX}abc").write_bytes(b"partial")
    (tmp_path / "keep.txt").write_text("k")
    assert remove_stale_temporaries(tmp_path) == 1
    assert [p.name for p in tmp_path.rglob("*") if p.is_file()] == ["keep.txt"]
