"""Wiring of ``miracle sweep``: the sweep stage fans out the training stage's runs, tiered by the tiers stage.

Stages never import each other, so this module hands ``stages.sweep.run`` the two entry points it needs:

- :func:`train_task`, shipped to each executor task (a worker process or a Ray task): it fixes torch's
  thread count (so a seed gives identical metrics whatever the executor and its width), builds the
  training stage's ``TrainConfig`` for the point and returns the run's metrics;
- :func:`cut_tiers`, run in the driver: ``miracle tiers`` on the sweep's own copy of the dataset.

:func:`check_tasks` builds every point's ``TrainConfig`` before anything runs, so a bad training setting in
the grid fails at once with its name, not in the middle of a sweep.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import torch

from stages.sweep import SweepConfig, SweepResult, TrainTask
from stages.sweep import run as run_sweep_stage
from stages.sweep.config import AXES, RESERVED, TierSpec
from stages.sweep.errors import GridError
from stages.sweep.plan import tasks
from stages.tiers import TiersConfig
from stages.tiers import run as run_tiers
from stages.train.config import TrainConfig
from stages.train.run import run as run_train

__all__ = ["check_tasks", "cut_tiers", "grid_settings", "run_sweep", "train_config", "train_task"]


#: A run is one task (one CPU) of the sweep: its folds run in that task, never in a pool or Ray job of
#: their own inside every task (``stages.sweep.config.RESERVED`` keeps these out of the grid).
_ONE_TASK = {"executor": "serial", "workers": 1}


def grid_settings() -> list[str]:
    """The training settings a grid may give (``TrainConfig``'s fields the sweep does not set itself)."""
    return sorted({f.name for f in dataclasses.fields(TrainConfig)} - set(RESERVED))


def train_config(task: TrainTask) -> TrainConfig:
    """The training stage's config of ``task`` (a setting it does not know is a :class:`GridError`)."""
    settings = task.settings() | _ONE_TASK
    unknown = sorted(set(settings) - {f.name for f in dataclasses.fields(TrainConfig)})
    if unknown:
        msg = (
            f"grid setting {', '.join(map(repr, unknown))} is not a training setting; "
            f"use the axes {', '.join(AXES)} or one of {', '.join(grid_settings())}"
        )
        raise GridError(msg)
    try:
        return TrainConfig(**settings)
    except (TypeError, ValueError) as err:  # e.g. folds="two": a comparison of text with a number
        shared = ", ".join(f"{k}={v!r}" for k, v in task.train)
        raise GridError(f"grid settings {shared}: {err}") from err


def train_task(task: TrainTask) -> dict[str, Any]:
    """One training run of the sweep (an executor task): the run's ``metrics.json`` content."""
    torch.set_num_threads(task.threads)
    return run_train(train_config(task)).metrics


def cut_tiers(dataset: Path, spec: TierSpec) -> None:
    """Tier the sweep's copy ``dataset``: ``spec`` tiers by count (an int) or by edges (a tuple)."""
    if isinstance(spec, int):
        config = TiersConfig(dataset=dataset, count=spec, workers=1, progress=False)
    else:
        config = TiersConfig(dataset=dataset, edges=tuple(spec or ()), workers=1, progress=False)
    run_tiers(config)


def check_tasks(config: SweepConfig) -> None:
    """Build every point's ``TrainConfig`` (raises on the first bad setting)."""
    for task in tasks(config):
        train_config(task)


def run_sweep(config: SweepConfig) -> SweepResult:
    """Check the grid, then run the sweep stage with the training and tiers stages wired in."""
    check_tasks(config)
    return run_sweep_stage(config, train=train_task, cut_tiers=cut_tiers)
