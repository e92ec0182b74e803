"""Training sweeps: a grid of training configurations run as executor tasks, one comparison table."""

from stages.sweep.config import SweepConfig, SweepGrid
from stages.sweep.grid import parse_grid
from stages.sweep.plan import SweepPoint, TrainTask
from stages.sweep.run import SweepResult, run

__all__ = ["SweepConfig", "SweepGrid", "SweepPoint", "SweepResult", "TrainTask", "parse_grid", "run"]
