"""The sweep stage's configuration: the grid of training configurations and where it runs.

A grid is the product of five axes, each a tuple of values; every run of the grid is one cross-validated
``miracle train`` run (K folds over participants, baselines on the same held-out episodes):

- ``tiers``: how the dataset's episodes are cut into curriculum tiers, ``None`` (as the dataset already
  has them), an ``int`` (that many equal-width bins by trial number) or a tuple of ints (bin edges, see
  ``miracle tiers --edges``);
- ``seeds``: training seeds (``--seed``: initial weights, batch order, bootstrap; the folds are the same
  for every seed, they are dealt from the sorted pseudonyms);
- ``curricula``: curriculum orders (``--curriculum``, the names of the ``miracle.metrics`` schema);
- ``features``: reward feature sets (``--features``, ``stages.common.nav.mdp.FEATURE_KINDS``; the alias
  ``default`` is read as the kind it stands for);
- ``stimulus``: what the model is given of the fly (``--stimulus``: ``causal``, the cue as seen so far,
  or ``centre``, the oracle reference given the whole track's circle centre).

``train`` holds the training settings every point shares (``folds``, ``epochs``, ``bc_epochs``, ...), as
sorted ``(name, value)`` pairs; the pipeline checks their names against the training stage's config
before anything runs. A setting the grid does not give keeps the training stage's default. ``threads`` is
the number of torch threads of every run, fixed so that a point gives identical metrics whatever the
executor and its width.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from schemas import load_schema
from stages.common.io.folders import require_apart
from stages.common.nav.mdp import DEFAULT_FEATURES, FEATURE_KINDS, canonical_kind
from stages.common.nav.reward_features import STIMULUS_MODES
from stages.common.runner.executor import EXECUTORS
from stages.sweep.errors import GridError, SweepConfigError

__all__ = ["AXES", "AXIS_SETTING", "CURRICULA", "RESERVED", "SweepConfig", "SweepGrid", "TierSpec"]

TierSpec = int | tuple[int, ...] | None
AXES = ("tiers", "seeds", "curricula", "features", "stimulus")
#: The training setting each axis sets (``tiers`` is the sweep's own: it cuts a copy of the dataset).
AXIS_SETTING = {"seeds": "seed", "curricula": "curriculum", "features": "features", "stimulus": "stimulus"}
#: Curriculum orders as the metrics contract names them.
CURRICULA: tuple[str, ...] = tuple(
    load_schema("miracle.metrics")["properties"]["settings"]["properties"]["curriculum"]["enum"]
)
#: Training settings the sweep sets itself: per point (the axes), per run folder, and one run = one task
#: (its folds run serially inside it, never a pool or a Ray job of their own).
RESERVED = ("dataset", "out", *AXIS_SETTING.values(), "progress", "executor", "workers")


def _check_tiers(spec: TierSpec) -> None:
    if spec is None:
        return
    if isinstance(spec, bool) or not isinstance(spec, int | tuple):
        raise GridError(
            f"grid tiers {spec!r}: give null, a tier count (3) or ascending trial edges ([10, 20])"
        )
    if isinstance(spec, int) and not 1 <= spec <= 100:
        raise GridError(f"grid tiers {spec}: a tier count must be 1-100")
    if isinstance(spec, tuple) and (
        not spec
        or not all(isinstance(e, int) and not isinstance(e, bool) and e >= 1 for e in spec)
        or list(spec) != sorted(set(spec))
    ):
        raise GridError(f"grid tiers {list(spec)}: edges must be ascending trial numbers >= 1")


def _check_names(axis: str, values: tuple[Any, ...], known: tuple[str, ...]) -> None:
    bad = [v for v in values if v not in known]
    if bad:
        raise GridError(f"grid {axis} {bad}: use some of {', '.join(known)}")


@dataclass(frozen=True)
class SweepGrid:
    """The axes of a sweep (see the module docstring) and the shared training settings."""

    tiers: tuple[TierSpec, ...] = (None,)
    seeds: tuple[int, ...] = (0,)
    curricula: tuple[str, ...] = ("best-first",)
    features: tuple[str, ...] = (DEFAULT_FEATURES,)
    stimulus: tuple[str, ...] = ("causal",)
    train: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        _check_names("features", self.features, FEATURE_KINDS)
        object.__setattr__(self, "features", tuple(canonical_kind(f) for f in self.features))
        for axis in AXES:
            values = getattr(self, axis)
            if not values:
                raise GridError(f"grid axis {axis!r} is empty; give at least one value")
            if len(set(values)) != len(values):
                raise GridError(f"grid axis {axis!r} repeats a value: {list(values)}")
        for spec in self.tiers:
            _check_tiers(spec)
        if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in self.seeds):
            raise GridError(f"grid seeds {list(self.seeds)}: seeds must be non-negative integers")
        _check_names("curricula", self.curricula, CURRICULA)
        _check_names("stimulus", self.stimulus, STIMULUS_MODES)
        names = [k for k, _ in self.train]
        reserved = sorted(set(names) & set(RESERVED))
        if reserved:
            raise GridError(f"grid settings {reserved} are set by the sweep; use the axes {', '.join(AXES)}")
        if len(set(names)) != len(names) or names != sorted(names):
            raise GridError(f"grid train settings {names}: each name once, sorted")

    @property
    def size(self) -> int:
        """Number of training runs: the product of the axes' lengths."""
        n = 1
        for axis in AXES:
            n *= len(getattr(self, axis))
        return n


@dataclass(frozen=True)
class SweepConfig:
    """What ``miracle sweep DATASET --out SWEEP --grid GRID`` does."""

    dataset: Path = field(
        metadata={
            "help": "dataset folder written by `miracle ingest`",
            "positional": True,
            "flag": "DATASET",
        }
    )
    out: Path = field(metadata={"help": "output folder of the sweep", "metavar": "SWEEP"})
    grid: SweepGrid = field(default_factory=SweepGrid)
    executor: str = field(default="local", metadata={"help": "where the runs execute", "choices": EXECUTORS})
    workers: int = field(default=1, metadata={"help": "runs at once", "metavar": "N"})
    retries: int = field(default=1, metadata={"help": "retries of a failed run", "metavar": "N"})
    threads: int = field(default=1, metadata={"help": "torch threads per run", "metavar": "N"})
    progress: bool = field(default=True, metadata={"help": "no progress bar"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        object.__setattr__(self, "out", Path(self.out))
        if self.executor not in EXECUTORS:
            raise SweepConfigError(f"--executor {self.executor!r}: use one of {', '.join(EXECUTORS)}")
        if not 1 <= self.workers <= 1024:
            raise SweepConfigError(f"--workers {self.workers}: must be between 1 and 1024")
        if not 0 <= self.retries <= 10:
            raise SweepConfigError(f"--retries {self.retries}: must be between 0 and 10")
        if not 1 <= self.threads <= 64:
            raise SweepConfigError(f"--threads {self.threads}: torch threads per run must be 1-64")
        require_apart(
            self.out,
            self.dataset,
            what="DATASET",
            advice="put the sweep in a folder of its own",
            error=SweepConfigError,
        )
