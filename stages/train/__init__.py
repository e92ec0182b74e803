"""Deep maximum causal entropy IRL per curriculum tier: ``miracle train DATASET --out RUN``.
Entry point :func:`run`; :func:`train_on_demos` is the same from demonstrations in memory."""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.train.config import CURRICULA, TrainConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.train.run import TrainResult, run, train_on_demos

__all__ = ["CURRICULA", "TrainConfig", "TrainResult", "run", "train_on_demos"]
lazy_exports(
    __name__,
    {"TrainResult": "stages.train.run", "run": "stages.train.run", "train_on_demos": "stages.train.run"},
)
