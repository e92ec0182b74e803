"""Training sweeps: a grid of training configurations run as executor tasks, one comparison table."""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.sweep.config import SweepConfig, SweepGrid

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.sweep.grid import parse_grid
    from stages.sweep.plan import SweepPoint, TrainTask
    from stages.sweep.run import SweepResult, run

__all__ = ["SweepConfig", "SweepGrid", "SweepPoint", "SweepResult", "TrainTask", "parse_grid", "run"]
lazy_exports(
    __name__,
    {
        "SweepPoint": "stages.sweep.plan",
        "SweepResult": "stages.sweep.run",
        "TrainTask": "stages.sweep.plan",
        "parse_grid": "stages.sweep.grid",
        "run": "stages.sweep.run",
    },
)
