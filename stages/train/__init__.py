"""Deep maximum causal entropy IRL per curriculum tier: ``miracle train DATASET --out RUN``.
Entry point :func:`run`; :func:`train_on_demos` is the same from demonstrations in memory."""

from stages.train.config import CURRICULA, TrainConfig
from stages.train.run import TrainResult, run, train_on_demos

__all__ = ["CURRICULA", "TrainConfig", "TrainResult", "run", "train_on_demos"]
