"""Studies simulated once per test session (small ones; the default-size one only where it matters)."""

from __future__ import annotations

from pathlib import Path

import pytest

from stages.simulate import SimulateConfig, SimulateResult, run


def simulate(base: Path, **kwargs: object) -> SimulateResult:
    config = SimulateConfig(out=base / "raw", truth_out=base / "truth.json", progress=False, **kwargs)  # type: ignore[arg-type]
    return run(config)


@pytest.fixture(scope="session")
def small_release(tmp_path_factory: pytest.TempPathFactory) -> SimulateResult:
    return simulate(tmp_path_factory.mktemp("release"), participants=4, n_training=5, n_testing=5)


@pytest.fixture(scope="session")
def small_legacy(tmp_path_factory: pytest.TempPathFactory) -> SimulateResult:
    base = tmp_path_factory.mktemp("legacy")
    return simulate(base, participants=3, n_training=5, n_testing=5, build="legacy")


@pytest.fixture(scope="session")
def default_study(tmp_path_factory: pytest.TempPathFactory) -> SimulateResult:
    return simulate(tmp_path_factory.mktemp("default"))
