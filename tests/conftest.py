"""Shared fixtures: the repo root, ../shared (skipped where absent), a seeded rng."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("MIRACLE_SHARED", REPO.parent / "shared"))


@pytest.fixture
def repo_root() -> Path:
    return REPO


@pytest.fixture
def shared_dir() -> Path:
    if not SHARED.is_dir():
        pytest.skip(f"{SHARED} not present (tests that read ../shared need it)")
    return SHARED


@pytest.fixture
def define_sample(shared_dir: Path) -> Path:
    path = shared_dir / "define-sample"
    if not path.is_dir():
        pytest.skip(f"{path} not present")
    return path


@pytest.fixture
def menagerie_root(shared_dir: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    path = shared_dir / "menagerie"
    if not (path / "unitree_go1").is_dir():
        pytest.skip(f"{path}/unitree_go1 not present")
    monkeypatch.setenv("MENAGERIE_ROOT", str(path))
    return path


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
