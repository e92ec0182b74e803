"""One BLAS thread per simulating process.

The policy's networks run as small numpy matrix products (a few thousand rows) every decision. OpenBLAS
spreads each over every core by default, and with the validation's workers already one per core, those
threads fight each other and the physics: on the 2-core machine the policy's reward maps cost 5x the CPU
time with the default threads (16 ms against 3.2 ms for one layer stack). So the worker processes start
with one BLAS thread each (the libraries read these variables when they load, which a spawned process
does afresh): :func:`one_blas_thread` sets them for the processes started inside it and restores the
parent's environment after.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["BLAS_THREADS", "one_blas_thread"]

BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Processes spawned inside start with one BLAS thread (a variable the user set is kept)."""
    before = {name: os.environ.get(name) for name in BLAS_THREADS}
    for name in BLAS_THREADS:
        os.environ.setdefault(name, "1")
    try:
        yield
    finally:
        for name, value in before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
