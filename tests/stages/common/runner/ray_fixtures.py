"""One local Ray instance per test session (Ray takes ~10 s to start); a tiny simulated study and dataset.

Import the fixtures into a test module (``from tests.stages.common.runner.ray_fixtures import ray_instance``);
the instance is started once per process and reused by every module that imports it, and the modules are
skipped cleanly where the ``ray`` extra is not installed.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate

RAY_CPUS = 2


@pytest.fixture(scope="session")
def ray_instance() -> Iterator[Any]:
    """The ``ray`` module with a local instance of ``RAY_CPUS`` CPUs (ours: shut down at the end)."""
    ray = pytest.importorskip("ray")
    started = not ray.is_initialized()
    if started:
        ray.init(
            num_cpus=RAY_CPUS, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING
        )
    yield ray
    if started:
        ray.shutdown()


@pytest.fixture(scope="session")
def tiny_raw(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small simulated DeFINE study (4 participants, 2 + 2 trials): RAW for ingest."""
    base = tmp_path_factory.mktemp("tiny-study")
    config = SimulateConfig(
        out=base / "raw",
        truth_out=base / "truth.json",
        participants=4,
        n_training=2,
        n_testing=2,
        progress=False,
    )
    simulate(config)
    return base


@pytest.fixture(scope="session")
def tiny_dataset(tiny_raw: Path) -> Path:
    """``tiny_raw`` ingested (serially) into a dataset, tiers not yet cut."""
    (tiny_raw / "key").write_text("k" * 64)
    out = tiny_raw / "dataset"
    ingest(
        IngestConfig(
            raw=tiny_raw / "raw",
            out=out,
            key=tiny_raw / "key",
            truth=tiny_raw / "truth.json",
            executor="serial",
            progress=False,
        )
    )
    return out
