"""A write error mid-run: the disk fills up (ENOSPC) or the output folder turns read-only (EROFS).

Tests run as root, and root ignores ``chmod``: a read-only folder would not refuse a single write. So both
faults are injected by monkeypatching, in this process:

- ENOSPC: every file the pipeline opens through ``os.fdopen`` (all atomic writes) gets a handle whose N-th
  ``write`` across the run writes half its bytes and raises ``OSError(ENOSPC)``, like a full disk;
- EROFS: from the N-th call on, ``os.open`` for writing, ``os.mkdir``, ``os.unlink``, ``os.rename`` and
  ``os.replace`` on paths inside the output folder raise ``OSError(EROFS)``, like a file system remounted
  read-only.

Either way: ``miracle ingest`` exits 2 with one line naming the problem, the folder holds no temporary,
and either no manifest (an unfinished dataset, never a wrong one) or, when the fault struck before the run
touched anything, the earlier dataset unchanged; the next run, fault gone, writes exactly the bytes of an
uninterrupted run.
"""

from __future__ import annotations

import errno
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pipeline.cli import main
from tests.robustness.study import ingest, temporaries, tree_digest

_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND


class _Counter:
    def __init__(self, fail_at: int) -> None:
        self.calls = 0
        self.fail_at = fail_at

    def hit(self) -> bool:
        """Count a call; True from the ``fail_at``-th on (never when ``fail_at`` is 0: counting only)."""
        self.calls += 1
        return self.calls >= self.fail_at > 0


class _FullDiskHandle:
    """A file handle whose N-th write (counted across handles) half-writes and raises ENOSPC."""

    def __init__(self, handle: Any, counter: _Counter) -> None:
        self._handle, self._counter = handle, counter

    def write(self, data: bytes) -> int:
        if self._counter.hit() and self._counter.calls == self._counter.fail_at:
            self._handle.write(data[: len(data) // 2])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return int(self._handle.write(data))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._handle, name)

    def __enter__(self) -> _FullDiskHandle:
        return self

    def __exit__(self, *exc: object) -> None:
        self._handle.close()


def full_disk(monkeypatch: pytest.MonkeyPatch, fail_at: int) -> _Counter:
    counter = _Counter(fail_at)
    real = os.fdopen

    def fdopen(fd: int, *args: Any, **kwargs: Any) -> Any:
        return _FullDiskHandle(real(fd, *args, **kwargs), counter)

    monkeypatch.setattr(os, "fdopen", fdopen)
    return counter


def read_only(monkeypatch: pytest.MonkeyPatch, folder: Path, fail_at: int) -> _Counter:
    counter = _Counter(fail_at)
    root = os.fsencode(folder.resolve())

    def inside(path: Any) -> bool:
        return os.fsencode(os.path.abspath(path)).startswith(root)  # noqa: PTH100

    def guard(name: str, real: Callable[..., Any], writes: Callable[..., bool]) -> None:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            if writes(*args, **kwargs) and inside(args[0]) and counter.hit():
                raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(args[0]))
            return real(*args, **kwargs)

        monkeypatch.setattr(os, name, wrapped)

    always = lambda *a, **k: True  # noqa: E731
    guard("open", os.open, lambda path, flags, *a, **k: bool(flags & _WRITE_FLAGS))
    for name in ("mkdir", "unlink", "rmdir", "rename", "replace"):
        guard(name, getattr(os, name), always)
    return counter


@pytest.fixture
def reference(sim_study: tuple[Path, Path], tmp_path: Path) -> tuple[Path, Path, dict[str, str]]:
    """``(raw, key, digest of an uninterrupted run)``."""
    raw, _ = sim_study
    key = tmp_path / "secrets" / "key"
    ingest(raw, tmp_path / "reference", key)
    return raw, key, tree_digest(tmp_path / "reference")


def _cli(raw: Path, out: Path, key: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(
        ["ingest", str(raw), "--out", str(out), "--key", str(key), "--no-progress", "--executor", "serial"]
    )
    return code, capsys.readouterr().err


def _check_failed_then_recovers(
    code: int,
    err: str,
    out: Path,
    before: dict[str, str],
    ref: tuple[Path, Path, dict[str, str]],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("miracle ingest: error: "), err
    raw, key, want = ref
    monkeypatch.undo()
    assert temporaries(out) == [] if out.exists() else True
    assert not (out / "manifest.json").exists() or tree_digest(out) == before
    ingest(raw, out, key, new_key=False)
    assert tree_digest(out) == want
    assert temporaries(out) == []


@pytest.mark.parametrize("previous", ["none", "complete"])
def test_disk_full_at_a_random_write(
    previous: str,
    reference: tuple[Path, Path, dict[str, str]],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    note: Callable[..., None],
) -> None:
    raw, key, _ = reference
    out, count = tmp_path / "out", tmp_path / "count"
    if previous == "complete":  # unchanged episodes are not rewritten: count writes from this state
        ingest(raw, count, key, new_key=False)
    counting = full_disk(monkeypatch, fail_at=0)
    ingest(raw, count, key, new_key=False)
    writes = counting.calls
    monkeypatch.undo()
    rng = np.random.default_rng(len(previous))
    for fail_at in sorted({1, writes, *rng.integers(1, writes + 1, size=3).tolist()}):
        shutil.rmtree(out, ignore_errors=True)
        if previous == "complete":
            ingest(raw, out, key, new_key=False)
        before = tree_digest(out) if out.exists() else {}
        full_disk(monkeypatch, fail_at)
        code, err = _cli(raw, out, key, capsys)
        assert "No space left on device" in err, (fail_at, writes, err)
        note(write_faults=1)
        _check_failed_then_recovers(code, err, out, before, reference, monkeypatch)


@pytest.mark.parametrize(
    ("previous", "fail_at"), [("complete", 1), ("complete", 2), ("complete", 3), ("complete", 8), ("none", 4),
                              ("none", 9), ("none", 20)]
)  # fmt: skip
def test_output_folder_turns_read_only(
    previous: str,
    fail_at: int,
    reference: tuple[Path, Path, dict[str, str]],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    note: Callable[..., None],
) -> None:
    """From the ``fail_at``-th mutating call inside the output folder on (1: the lock; later: mid-run)."""
    raw, key, _ = reference
    out = tmp_path / "out"
    if previous == "complete":
        ingest(raw, out, key, new_key=False)
    before = tree_digest(out) if out.exists() else {}
    read_only(monkeypatch, out, fail_at)
    code, err = _cli(raw, out, key, capsys)
    note(write_faults=1)
    if code == 0:  # the fault came after the last write of a run that changed nothing
        monkeypatch.undo()
        assert tree_digest(out) == reference[2]
        return
    assert "Read-only file system" in err, err
    _check_failed_then_recovers(code, err, out, before, reference, monkeypatch)
