"""An exclusive lock on an output folder, so two runs never interleave their writes.

The lock is ``fcntl.flock`` on ``<folder>/.lock``: the kernel drops it when the process dies (SIGKILL
included), so a crashed run never leaves a stale lock behind.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from schemas.errors import InputError, LockError

LOCK_NAME = ".lock"

__all__ = ["LOCK_NAME", "output_lock"]


@contextmanager
def output_lock(folder: Path) -> Iterator[Path]:
    """Hold the lock of ``folder`` (created if needed) for the block; refuse if another run holds it."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        msg = f"{folder}: cannot create the output folder's lock ({err.strerror or err})"
        raise InputError(msg) from err
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as err:
            msg = (
                f"{folder}: another run is writing to this folder; wait for it to finish or use another --out"
            )
            raise LockError(msg) from err
        yield folder
    finally:
        os.close(fd)
