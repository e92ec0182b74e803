"""Atomic writes: a file is either absent or complete, never half-written.

Each write goes to a temporary file in the destination's folder, is flushed and fsynced, then renamed over
the destination (``os.replace`` is atomic on POSIX). A crash leaves at most a ``.tmp-*`` file, which
:func:`remove_stale_temporaries` sweeps on the next run.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from schemas.errors import InputError

TMP_PREFIX = ".tmp-"

__all__ = [
    "TMP_PREFIX",
    "atomic_open",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "canonical_json",
    "remove_stale_temporaries",
]


@contextmanager
def atomic_open(path: Path) -> Iterator[IO[bytes]]:
    """Open a binary file that appears at ``path`` only when the block ends without an error."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=TMP_PREFIX, dir=path.parent)
    except OSError as err:
        msg = f"{path}: cannot write here ({err.strerror or err}); check the folder exists and is writable"
        raise InputError(msg) from err
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        tmp.chmod(0o644)  # mkstemp makes 0600 files; datasets are meant to be read
        tmp.replace(path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        msg = f"{path}: write failed ({err.strerror or err}); nothing was written, rerun when fixed"
        raise InputError(msg) from err
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path) as handle:
        handle.write(data)


def atomic_write_text(path: Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def canonical_json(obj: Any) -> str:
    """Deterministic JSON (sorted keys, fixed separators, trailing newline): reruns give the same bytes."""
    return json.dumps(obj, sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def atomic_write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as canonical JSON to ``path`` atomically."""
    atomic_write_text(path, canonical_json(obj))


def remove_stale_temporaries(folder: Path) -> int:
    """Delete ``.tmp-*`` files a crashed run left below ``folder``; return how many."""
    count = 0
    for tmp in Path(folder).rglob(f"{TMP_PREFIX}*"):
        if tmp.is_file():
            tmp.unlink(missing_ok=True)
            count += 1
    return count
