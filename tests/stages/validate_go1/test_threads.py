"""Worker processes start with one BLAS thread; the parent's environment is left as it was."""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import pytest

from stages.validate_go1.threads import BLAS_THREADS, one_blas_thread


def _child_env() -> dict[str, str | None]:
    return {name: os.environ.get(name) for name in BLAS_THREADS}


def test_spawned_workers_get_one_blas_thread_and_the_parent_is_restored(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    for name in BLAS_THREADS:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "3")  # a user's own setting is kept
    with one_blas_thread(), ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        child = pool.submit(_child_env).result()
    assert child == {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "3"}
    assert _child_env() == {"OPENBLAS_NUM_THREADS": None, "OMP_NUM_THREADS": None, "MKL_NUM_THREADS": "3"}
