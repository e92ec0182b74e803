"""Fixtures of the handoff tests: the tiny dataset and bundles of it (built once per test session)."""

from __future__ import annotations

from pathlib import Path

import pytest

from stages.handoff import HandoffConfig, run
from tests.stages.handoff.tiny_dataset import make_dataset

TIERS = {"training": 1, "test": 2}


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tiny dataset with tiers (treat as read-only)."""
    return make_dataset(tmp_path_factory.mktemp("tiny") / "dataset", TIERS)


@pytest.fixture(scope="session")
def rosbag_bundle(tiny_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A ``--format rosbag2`` bundle of the tiny dataset (treat as read-only; copy it to change it)."""
    out = tmp_path_factory.mktemp("bundle") / "bundle"
    run(HandoffConfig(tiny_dataset, out, formats=("rosbag2",), progress=False))
    return out


@pytest.fixture(scope="session")
def tiered_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A rosbag2 bundle of a tiny dataset that went through `miracle tiers` (tiers report, figure and
    splits.json listed in its manifest), marked simulated with a simulator marker (read-only)."""
    from stages.tiers import TiersConfig  # noqa: PLC0415
    from stages.tiers import run as tiers  # noqa: PLC0415

    root = tmp_path_factory.mktemp("tiered")
    dataset = make_dataset(root / "dataset")
    tiers(TiersConfig(dataset, count=2, workers=1, progress=False))
    marker = root / "raw" / ".miracle-simulate.json"
    marker.parent.mkdir()
    marker.write_text(
        '{"build": "release", "experiments": ["scenario1_keyboard"], "format": "miracle.simulate_marker/1", '
        '"participants": 2, "seed": 7}'
    )
    out = root / "bundle"
    run(
        HandoffConfig(
            dataset, out, formats=("rosbag2",), origin="simulated", simulation=marker, progress=False
        )
    )
    return out
