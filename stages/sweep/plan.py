"""The sweep's plan: every grid point, its run folder, and the task that trains it.

Points are the product of the axes in the order tiers, features, stimulus, curricula, seeds (the table's
order). A point's name is its folder under ``SWEEP/runs/``:
``tiers-<tag>_<features>_<stimulus>_<curriculum>_seed-<n>`` with tag ``data`` (the dataset's own
tiers), ``3`` (three bins) or ``e10-20`` (edges 10 and 20). Points that cut tiers train on
``SWEEP/datasets/tiers-<tag>/``, a copy of DATASET whose episodes are hard links and whose manifest
carries those tiers (``stages.sweep.datasets``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stages.sweep.config import SweepConfig, SweepGrid, TierSpec

__all__ = ["RUNS_DIR", "SweepPoint", "TrainTask", "dataset_for", "points", "tasks", "tier_tag"]

RUNS_DIR = "runs"
DATASETS_DIR = "datasets"


def tier_tag(spec: TierSpec) -> str:
    """``data`` / ``3`` / ``e10-20``: the tiers setting in a folder name."""
    if spec is None:
        return "data"
    if isinstance(spec, int):
        return str(spec)
    return "e" + "-".join(str(e) for e in spec)


@dataclass(frozen=True)
class SweepPoint:
    """One training configuration of the grid."""

    tiers: TierSpec
    features: str
    stimulus: str
    curriculum: str
    seed: int

    @property
    def name(self) -> str:
        return (
            f"tiers-{tier_tag(self.tiers)}_{self.features}_{self.stimulus}_{self.curriculum}_seed-{self.seed}"
        )

    def axes(self) -> dict[str, Any]:
        """The point's values as plain JSON (edges as a list)."""
        tiers = list(self.tiers) if isinstance(self.tiers, tuple) else self.tiers
        return {
            "tiers": tiers,
            "features": self.features,
            "stimulus": self.stimulus,
            "curriculum": self.curriculum,
            "seed": self.seed,
        }

    def settings(self) -> dict[str, Any]:
        """The training settings the point sets (``seed``, ``curriculum``, ``features``, ``stimulus``)."""
        return {
            "seed": self.seed,
            "curriculum": self.curriculum,
            "features": self.features,
            "stimulus": self.stimulus,
        }


@dataclass(frozen=True)
class TrainTask:
    """What one executor task trains: the point, its dataset and run folder, the shared settings."""

    point: SweepPoint
    dataset: Path
    out: Path
    train: tuple[tuple[str, Any], ...]
    threads: int

    def settings(self) -> dict[str, Any]:
        """Keyword arguments of the training stage's config for this run."""
        return {
            **dict(self.train),
            "dataset": self.dataset,
            "out": self.out,
            **self.point.settings(),
            "progress": False,
        }


def points(grid: SweepGrid) -> list[SweepPoint]:
    """Every point of ``grid``, in table order."""
    product = itertools.product(grid.tiers, grid.features, grid.stimulus, grid.curricula, grid.seeds)
    return [SweepPoint(t, f, m, c, s) for t, f, m, c, s in product]


def dataset_for(config: SweepConfig, spec: TierSpec) -> Path:
    """The dataset a point with tiers ``spec`` trains on."""
    return config.dataset if spec is None else config.out / DATASETS_DIR / f"tiers-{tier_tag(spec)}"


def tasks(config: SweepConfig) -> list[TrainTask]:
    """One :class:`TrainTask` per point, in table order (absolute paths: a cluster's workers have their
    own working directory, and SWEEP and DATASET are on storage every node mounts at the same path)."""
    return [
        TrainTask(
            point=p,
            dataset=dataset_for(config, p.tiers).resolve(),
            out=(config.out / RUNS_DIR / p.name).resolve(),
            train=config.grid.train,
            threads=config.threads,
        )
        for p in points(config.grid)
    ]
