"""The simulated dataset a benchmark measures on: simulated people, ingested under a folder."""

from __future__ import annotations

from pathlib import Path

from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate

__all__ = ["simulated_dataset"]


def simulated_dataset(root: Path, participants: int) -> Path:
    """Simulate ``participants`` people into ``root/raw`` and ingest them into ``root/dataset`` (returned)."""
    raw, truth = root / "raw", root / "truth.json"
    simulate(SimulateConfig(out=raw, truth_out=truth, participants=participants, progress=False))
    dataset = root / "dataset"
    ingest(IngestConfig(raw=raw, out=dataset, key=root / "key", new_key=True, truth=truth, progress=False))
    return dataset
